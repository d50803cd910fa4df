#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang in ./build-fuzz and runs each for SECONDS
# (default 60) from its seed corpus (fuzz/corpus/<target>); fails on any finding (crash,
# sanitizer report, hang, an exception other than erythro::Error). Installs clang and its
# runtimes from Debian packages if missing (idempotent, like scripts/setup.sh).
# New inputs the fuzzer finds go to build-fuzz/corpus/, never into the committed seeds; a finding
# is written to build-fuzz/findings/<target>/ (reproduce: build-fuzz/fuzz/<target> FILE).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"

packages=(clang libclang-rt-14-dev cmake ninja-build libeigen3-dev libtomlplusplus-dev
          libcgal-dev libgmp-dev libmpfr-dev libboost-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "fuzz: installing ${missing[*]}" >&2
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# -O1 -g with asserts on (no NDEBUG); fuzz/CMakeLists.txt adds -fsanitize=fuzzer,address,undefined.
cmake -S . -B build-fuzz -G Ninja -DERYTHRO_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" >/dev/null
targets=(fuzz_off fuzz_ply fuzz_obj fuzz_stl fuzz_vtk fuzz_scene)
cmake --build build-fuzz -j "${JOBS:-2}" --target "${targets[@]}"

export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
for t in "${targets[@]}"; do
  seeds="fuzz/corpus/${t#fuzz_}"
  work="build-fuzz/corpus/$t"
  findings="build-fuzz/findings/$t"
  mkdir -p "$work" "$findings"
  echo "fuzz: $t for ${seconds}s (seeds $seeds)" >&2
  # -timeout: an input taking over 10 s is a hang; -rss_limit_mb: one over 2 GB is a finding.
  if ! "build-fuzz/fuzz/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -max_len=16384 -print_final_stats=1 -artifact_prefix="$findings/" "$work" "$seeds" \
      >"build-fuzz/$t.log" 2>&1; then
    echo "fuzz: $t found a problem; the input is in $findings/:" >&2
    tail -n 40 "build-fuzz/$t.log" >&2
    status=1
  else
    grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" "build-fuzz/$t.log" |
      sed "s/^/fuzz: $t: /" >&2
  fi
done
exit $status
