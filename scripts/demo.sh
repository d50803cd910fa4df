#!/usr/bin/env bash
# The main job: set up, build, and run the optical-tweezers study of the paper (Fig. 8) on the
# paper's 28,673-vertex network, compared with Mills et al. (2004). About 2-3 minutes on 2 cores.
# Extra arguments go to `erythro stretch` (e.g. --vertices 7000 --level 5 for a quick look).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh erythro  # the program only: the test command builds the rest
out=out/tweezers
./build/erythro stretch --scene studies/scenes/fig8.toml --out "$out" "$@"
echo
echo "Results in $out/:"
for f in tweezers.png sections.png tweezers.csv experiment.csv tweezers.json stretch_100pN.vtp stretch_200pN.vtp; do
  if [ -e "$out/$f" ]; then echo "  $out/$f"; fi
done
echo "(tweezers.png: diameters against force with the experiment; experiment.csv: the difference at each experimental force)"
