#!/usr/bin/env bash
# The Stillinger-Weber calibration of docs/studies.md at a small size: the paper's recipe scaled
# to the level-4 icosahedron (2,562 vertices, 769 deleted: 1,793 particles at the paper's
# density), then the degree-4 (15% more deleted) and degree-3 (35% more) networks for each
# triplet strength lambda. Prints the R_C degree histogram of each quenched network.
#   bash scripts/liquid_scan.sh [OUT] [theta0_deg] [lambda ...]     (defaults: 90, 40 50 60)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/liquid_scan}
theta0=${2:-90}
shift 2 || shift $# || true
lambdas=("$@")
[ ${#lambdas[@]} -gt 0 ] || lambdas=(40 50 60)
mkdir -p "$out"
r1=$(python3 -c 'print(3270 * (1793 / 28673) ** 0.5)')
r0=$(python3 -c "print($r1 * 3.98 / 3.27)")
cat > "$out/lj.toml" <<TOML
study = "generate"
name = "scan_lj"
[start]
icosahedron_level = 4
delete = 769
[surface]
radius_start_nm = $r0
radius_end_nm = $r1
[schedule]
transform_steps = 4000
kT_start = 1.0
equilibrate_steps = 4000
[statistics]
plot = false
TOML
./build/erythro generate --scene "$out/lj.toml" --out "$out/lj" --quiet > /dev/null
for lambda in "${lambdas[@]}"; do
  for del in 269 628; do
    name="sw_theta${theta0}_lambda${lambda}_delete${del}"
    cat > "$out/$name.toml" <<TOML
study = "generate"
name = "$name"
[start]
from = "network"
network = "lj.toml"
delete = $del
seed = 2
[liquid]
potential = "stillinger_weber"
sw_theta0_deg = $theta0
sw_lambda = $lambda
[surface]
radius_start_nm = $r1
radius_end_nm = $r1
[schedule]
transform_steps = 0
kT_start = 0.1
kT_step = 0.1
equilibrate_steps = 6000
dt_tau = 0.003
[statistics]
plot = false
TOML
    ./build/erythro generate --scene "$out/$name.toml" --out "$out/$name" --quiet > /dev/null
    python3 - "$out/$name/stats.json" "$name" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
h = j["degree_histogram"]
print("%-36s %5d particles  mean %.2f  " % (sys.argv[2], j["vertices"], j["mean_degree"]) +
      "  ".join("d%s %.1f" % (k, v) for k, v in sorted(h.items(), key=lambda kv: int(kv[0])) if v >= 0.5))
PY
  done
done
