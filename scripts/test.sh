#!/usr/bin/env bash
# Installs, builds, and runs the whole test suite (unit, biaxial, shapes, cli, stability, and the
# YADE and LIGGGHTS cross-checks) through ctest. Extra arguments go to ctest (e.g. -L yade).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build -j"$jobs" --output-on-failure --timeout 900 "$@"
