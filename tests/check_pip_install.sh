#!/usr/bin/env bash
# `pip install --no-build-isolation .` (issue 18, part 2; ctest python_pip_install; docs/python.md,
# Install): into a fresh virtual environment with Debian's site packages, from the source tree,
# with CMake building the module in the test's build directory (so it only checks that the target
# is up to date there). Then, outside the source tree and with neither CLUMP2D_DATA_DIR nor
# PYTHONPATH set, the environment's python imports the installed module, finds the shape library in
# <venv>/share/clump2d (an [assembly] of the high series needs it) and steps a scene.
#   check_pip_install.sh SOURCE_DIR BUILD_DIR SCRATCH_DIR
set -u
src=$1 build=$2 out=$3
fail() { echo "python_pip_install: FAILED: $1"; exit 1; }
rm -rf "$out" && mkdir -p "$out"
/usr/bin/python3.11 -m venv --system-site-packages "$out/venv" || fail "python3.11 -m venv (Debian python3.11-venv)"
(cd "$src" && CLUMP2D_CMAKE_BUILD_DIR="$build" "$out/venv/bin/pip" install --no-build-isolation --no-index . \
  > "$out/pip.log" 2>&1) || { tail -20 "$out/pip.log"; fail "pip install"; }
grep -q "Successfully installed clump2d" "$out/pip.log" || fail "pip did not report the install"
cd "$out" && env -u CLUMP2D_DATA_DIR -u PYTHONPATH "$out/venv/bin/python" - "$out" <<'PY' || fail "the installed module"
import pathlib, sys
import clump2d
venv = pathlib.Path(sys.argv[1]) / "venv"
where = pathlib.Path(clump2d.__file__).resolve()
assert venv in where.parents, "imported %s, not the environment's module" % where
sim = clump2d.Simulation({
    "scene": {"steps": 100, "density": 2000.0},
    "cell": {"periodic": True},
    "assembly": {"series": "high", "count": 30, "solid_fraction": 0.4, "seed": 1, "boundary": "periodic"},
    "engine": [{"type": "verlet_collider"}, {"type": "linear_spring", "kn": 1e8, "ks": 1e8, "mu": 0.5},
               {"type": "leapfrog"}, {"type": "critical_timestep", "safety": 0.5}],
})
sim.step(100)
print("installed at", where, "; data", venv / "share/clump2d", "; 30 grains of", len(sim.elements["x"]),
      "elements stepped to", sim.steps_done)
assert (venv / "share/clump2d/cases").is_dir() and sim.steps_done == 100
PY
echo "python_pip_install: ok"
