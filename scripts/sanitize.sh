#!/usr/bin/env bash
# Builds erythro with AddressSanitizer + UndefinedBehaviorSanitizer in ./build-asan and runs the
# whole test suite under them: the "asan" presets of CMakePresets.json (-O2 -g with asserts on, no
# benchmarks; ASAN_OPTIONS and UBSAN_OPTIONS for the build, which lists the tests
# by running them, and for the tests). Any sanitizer report fails the run; tests that run the
# `erythro` program run its sanitized build.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset asan >/dev/null
# SANITIZE_TARGETS (space-separated test targets, e.g. "core_test_energy studies_test_cli"):
# build only those (and what they need); the tests of the others are then listed as
# <target>_NOT_BUILT, which a ctest -E '_NOT_BUILT' leaves out.
targets=()
for t in ${SANITIZE_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build --preset asan -j "${JOBS:-2}" "${targets[@]}"
ctest --preset asan -j "${JOBS:-2}" "$@"
