#!/usr/bin/env bash
# Installs what clump2d needs from Debian 12 packages (as root, or through sudo) and builds it in
# build/ (Release). Idempotent: a second call only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libboost-dev libssl-dev libpugixml-dev
  libgtest-dev libgmock-dev libbenchmark-dev pybind11-dev
  python3.11 python3.11-dev python3-numpy python3-matplotlib python3-vtk9
  python3-opencv python3-skimage
  paraview python3-paraview xvfb xauth ffmpeg librsvg2-bin
  python3-pip python3.11-venv python3-setuptools python3-wheel
  yade liggghts snakemake
  munge slurmctld slurmd slurm-client
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCLUMP2D_WERROR="${CLUMP2D_WERROR:-OFF}"
cmake --build build -j"$jobs"
