#!/usr/bin/env bash
# Beyond the paper: re-liquefaction on a numerically deflated shape. A sphere network is deflated
# to 65% of its volume with Eq. 1 (erythro deflate; its in-plane reference stays the sphere, so
# the shape stores shear), then the same vertices remodel as a liquid on that deflated shape,
# with Delaunay flips restricted to it (erythro generate --mesh). Prints the triangle shear
# energy before and after. About a minute on 2 cores at the default size.
#   bash scripts/reliquefy_demo.sh [OUT] [deflate flags, e.g. --level 5 --vertices 7168]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/reliquefy}
shift || true
bash scripts/build.sh erythro
./build/erythro deflate --level 4 --vertices 1793 --k-bend-values 200 --steps 10 \
  --no-stability --no-plot --quiet --out "$out/deflate" "$@"
shape="$out/deflate/kbend200_inplane1_deflation.ply"
./build/erythro generate --scene studies/scenes/reliquefy.toml --mesh "$shape" --out "$out/reliquefied"
echo
echo "The deflated network: $shape (its sphere reference kept)"
echo "Re-liquefied on the same shape: $out/reliquefied/network.ply, stats.json, render.png"
