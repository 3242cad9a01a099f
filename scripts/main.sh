#!/usr/bin/env bash
# The main job: install, build, and run the default biaxial test of clumped grains; prints
# phi_max and the dilation and where the outputs went (runs/default/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
out=${1:-runs/default}
./build/bin/clump2d run cases/biaxial/default.toml --out "$out"
./build/bin/clump2d plot "$out" || echo "main: plotting failed (matplotlib for /usr/bin/python3.11 missing?)"
echo "main: outputs in $out (series.csv, summary.json, snapshots, plots)"
