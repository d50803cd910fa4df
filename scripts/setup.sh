#!/usr/bin/env bash
# Installs what erythro needs to build and test, from Debian 12 packages. Idempotent: installs
# only what is missing, and does nothing (no network) when everything is there.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev            # dense and sparse linear algebra
  libnlopt-cxx-dev         # L-BFGS
  libceres-dev             # Levenberg-Marquardt of erythro calibrate
  libsuitesparse-dev       # CHOLMOD
  libopenblas0-serial      # fast BLAS for CHOLMOD (serial: threaded BLAS is slower on its small blocks)
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev  # Delaunay triangulation on the sphere
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev libspectra-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-matplotlib       # figures (scripts/plot.py)
  pybind11-dev python3-numpy python3-scipy python3-pytest  # the Python module and its tests
  python3-distributed      # erythro sweep (dask.distributed; docs/sweeps.md)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "setup: installing ${missing[*]}" >&2
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
