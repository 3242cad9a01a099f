#!/usr/bin/python3.11
"""The Python module fails as `clump2d run` does (ctest python_module_guards, label stability):
clump2d.run() on a scene that blows up raises clump2d.NumericalError (a RuntimeError) naming the
step and the reason, instead of returning arrays of NaN; a bad scene raises clump2d.InputError.

    test_module_guards.py MODULE_DIR SCRATCH_DIR
"""
import math
import pathlib
import sys

import clump2d  # the module's directory (argv[1]) on PYTHONPATH: tests/scripts.cmake

scratch = pathlib.Path(sys.argv[2])
scratch.mkdir(parents=True, exist_ok=True)

# Ten pre-compressed discs in a row between walls at 1.5 x the true critical timestep (the row of
# tests/test_stability_blowup.cpp), one row per 10^6 steps.
r, n = 0.01, 10
ov = 1e-3 * r
pitch, right = 2 * r - ov, 2 * r * n - ov * (n + 1)
lines = ["[scene]", 'name = "row"', "density = 1000.0", "steps = 20000", "output_interval = 1000000",
         "allow_initial_overlap = true", "allow_unstable_dt = true", "snapshots = false",
         "[[wall]]", 'name = "left"', "point = [0.0, 0.0]", "normal = [1.0, 0.0]",
         "[[wall]]", 'name = "right"', f"point = [{right!r}, 0.0]", "normal = [-1.0, 0.0]"]
for i in range(n):
    lines += ["[[grain]]", f"elements = [[{r - ov + i * pitch!r}, 0.0, {r!r}]]"]
    if i == n // 2:
        lines.append("velocity = [0.002, 0.0]")
safety = 1.5 / math.sqrt(2 * (1 + math.cos(math.pi / (n + 1))) / 4)
lines += ["[[engine]]", 'type = "verlet_collider"', "[[engine]]", 'type = "linear_spring"', "kn = 1e6", "ks = 1e5",
          "mu = 0.0", "[[engine]]", 'type = "leapfrog"', "[[engine]]", 'type = "critical_timestep"',
          f"safety = {safety!r}", "interval = 1"]
scene = scratch / "row.toml"
scene.write_text("\n".join(lines) + "\n")

try:
    out = clump2d.run(str(scene))
except clump2d.NumericalError as e:
    assert "numerical blow-up at step" in str(e) and "timestep is too large" in str(e), e
    assert isinstance(e, RuntimeError)
    print("python_module_guards: NumericalError:", e)
else:
    sys.exit(f"python_module_guards: FAIL: clump2d.run returned ({len(out['step'])} rows, last kinetic "
             f"{out['kinetic'][-1]}) instead of raising")

bad = scratch / "bad.toml"
bad.write_text('[scene]\nname = "bad"\nstepz = 10\n')
try:
    clump2d.run(str(bad))
except clump2d.InputError as e:
    assert "stepz" in str(e), e
    print("python_module_guards: InputError:", e)
else:
    sys.exit("python_module_guards: FAIL: a bad scene did not raise InputError")
print("python_module_guards: ok")
