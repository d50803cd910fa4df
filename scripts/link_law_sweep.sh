#!/usr/bin/env bash
# Beyond the paper: which link law and persistence length bring the tweezers diameters closest
# to Mills et al. (2004), with the shear modulus in the experimental 4-10 uN/m? Runs the Fig. 8
# study for each configuration and prints a table of the mean relative errors and moduli.
#   bash scripts/link_law_sweep.sh [OUT] [extra stretch flags, e.g. --level 5 --vertices 7168]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/link_law_sweep}
shift || true
mkdir -p "$out"
configs=(
  "wlc_p7.5|--p 7.5"
  "wlc_p10|--p 10"
  "wlc_p12.5|--p 12.5"
  "wlc_p15|--p 15"
  "fene_matched|--link-law fene"
  "hardening_p12.5|--link-law wlc_hardening --p 12.5"
  "hardening_p15|--link-law wlc_hardening --p 15"
  "hardening_p12.5_beta30|--link-law wlc_hardening --p 12.5 --hardening-beta 30"
)
for c in "${configs[@]}"; do
  name=${c%%|*}
  flags=${c#*|}
  echo "sweep: $name ($flags)" >&2
  # shellcheck disable=SC2086
  ./build/erythro stretch --scene studies/scenes/fig8.toml --out "$out/$name" --no-plot --quiet \
    $flags "$@" || echo "sweep: $name did not converge everywhere (exit $?)" >&2
  # shellcheck disable=SC2086
  ./build/erythro moduli --json $flags > "$out/$name/moduli.json"
done
/usr/bin/python3 - "$out" "${configs[@]}" <<'PY'
import json, sys
out = sys.argv[1]
print("| configuration | mu (uN/m) | mean axial error | mean transverse error | RMS axial (um) | RMS transverse (um) |")
print("|---|---|---|---|---|---|")
for c in sys.argv[2:]:
    name = c.split("|")[0]
    e = json.load(open(f"{out}/{name}/tweezers.json"))["experiment"]
    mu = json.load(open(f"{out}/{name}/moduli.json"))["mu_uN_per_m"]["closed_form"]
    print("| %s | %.2f | %.1f%% | %.1f%% | %.2f | %.2f |" % (
        name, mu, 100 * e["mean_axial_rel_error"], 100 * e["mean_transverse_rel_error"],
        e["rms_axial_diff_um"], e["rms_transverse_diff_um"]))
PY
