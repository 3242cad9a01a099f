#!/usr/bin/env bash
# ctest paraview_pvd (label vtk): a short periodic biaxial run with VTK frames, opened in ParaView
# by tests/paraview/check_paraview.py under pvpython. Exit 77 (ctest SKIP_RETURN_CODE) with the
# reason where ParaView cannot start: no pvpython, no display and no xvfb-run, or a render view
# that fails to open.
#   paraview_check.sh CLUMP2D SOURCE_DIR SCRATCH_DIR
set -u
clump2d=$1 source=$2 scratch=$3
skip() { echo "SKIP: $*"; exit 77; }

command -v pvpython >/dev/null ||
  skip "pvpython not found (Debian 12: apt-get install paraview python3-paraview; scripts/setup.sh installs them)"
# Debian's ParaView renders through X (no EGL or OSMesa build): a virtual X server where there is no
# display. -noreset: Xvfb otherwise resets when its last client disconnects, and ParaView, which
# opens and closes a probe connection first, then meets a server that drops its next connection
# ("bad X server connection").
if command -v xvfb-run >/dev/null; then
  pvpython=(xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" pvpython)
elif [ -n "${DISPLAY:-}" ]; then
  pvpython=(pvpython)
else
  skip "no display and no xvfb-run (Debian 12: apt-get install xvfb xauth)"
fi

rm -rf "$scratch"
mkdir -p "$scratch"
probe='from paraview import simple as pv
v = pv.CreateView("RenderView"); pv.Render(v); print("paraview-started")'
if ! "${pvpython[@]}" -c "$probe" >"$scratch/probe.log" 2>&1 || ! grep -q paraview-started "$scratch/probe.log"; then
  skip "ParaView cannot open a render view: $(grep -v '^ *[0-9]* *0x' "$scratch/probe.log" | tail -3 | tr '\n' ' ')"
fi

# 40 grains through the four biaxial stages, a frame every 2500 steps (6932 steps, < 1 s).
"$clump2d" run "$source/tests/reference/scenes/biaxial_periodic.toml" --out "$scratch/run" --quiet || {
  echo "paraview_check: the run failed"; exit 1; }
"${pvpython[@]}" "$source/tests/paraview/check_paraview.py" "$source" "$scratch/run" "$scratch/out" 2>"$scratch/stderr.log"
rc=$?
# ParaView's own warnings go to stderr; shown only when the check failed.
[ $rc -eq 0 ] || grep -v '^ *[0-9]* *0x' "$scratch/stderr.log" | tail -20
exit $rc
