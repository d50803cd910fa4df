#!/usr/bin/env bash
# The main job: set up, build, and run the demo study (network, energy by term, moduli).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/erythro demo --out out/demo "$@"
