#!/usr/bin/env bash
# Installs dependencies (if missing) and builds erythro in ./build (Release by default): every
# target, or only the targets given (e.g. `bash scripts/build.sh erythro` for the program alone).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j "${JOBS:-2}" "${targets[@]}"
