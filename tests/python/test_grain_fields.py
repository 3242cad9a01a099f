#!/usr/bin/python3.11
"""Every per-grain field of the table (core/grain_fields.hpp, clump2d.grain_fields()) shows in each
output it is marked for, by name and in the table's order: Simulation.grains's views (writeable
where marked), the scene dict (Simulation.state()['grains']), the grains .vtp frame's point data
and `clump2d export`'s grain objects (ctest python_grain_fields, label cli). So a field added to
the table and forgotten by one output fails here. The state file's arrays: test_grain_fields.cpp.

    test_grain_fields.py MODULE_DIR CLUMP2D_BINARY SCRATCH_DIR
"""
import json
import pathlib
import re
import subprocess
import sys

import clump2d  # the module's directory (argv[1]) on PYTHONPATH: tests/scripts.cmake

binary, scratch = sys.argv[2], pathlib.Path(sys.argv[3])
scratch.mkdir(parents=True, exist_ok=True)
failures = []


def check(name, ok, detail=""):
    print("%-64s %s %s" % (name, "ok" if ok else "FAILED", detail))
    if not ok:
        failures.append(name)


SCENE = """[scene]
steps = 5
dt = 1e-6
[[grain]]
elements = [[0.0, 0.0, 0.01], [0.012, 0.0, 0.01]]
[[grain]]
elements = [[0.05, 0.0, 0.01]]
[[engine]]
type = "verlet_collider"
[[engine]]
type = "linear_spring"
kn = 1e7
ks = 1e7
mu = 0.5
[[engine]]
type = "leapfrog"
"""

fields = clump2d.grain_fields()
names = [f["name"] for f in fields]
check("the table lists the grain fields", len(names) >= 18 and len(set(names)) == len(names), str(len(names)))


def marked(key):
    return [f["name"] for f in fields if f[key]]


sim = clump2d.Simulation(SCENE)
views = sim.grains
check("Simulation.grains: the viewed fields, in order", list(views) == marked("python_view"), str(list(views)))
wrong = [f["name"] for f in fields if f["python_view"] and views[f["name"]].flags.writeable != f["writeable"]]
check("Simulation.grains: writeable exactly where marked", not wrong, str(wrong))
state = sim.state()["grains"]
check("scene dict: the marked fields, in order", list(state) == marked("scene_dict"), str(list(state)))

sim.write_vtk(str(scratch / "frames"))
vtp = next((scratch / "frames" / "vtk").glob("grains_*.vtp")).read_bytes().decode("latin-1")  # binary appended data
point_data = vtp[vtp.index("<PointData"):vtp.index("</PointData>")]
arrays = re.findall(r'Name="([^"]+)"', point_data)
want = []
for f in fields:
    if f["vtk"] and f["vtk"] not in want:
        want.append(f["vtk"])
missing = [a for a in want if a not in arrays]
check("grains .vtp: every field's array", not missing, "missing %s of %s" % (missing, arrays))

scene_path = scratch / "scene.toml"
scene_path.write_text(SCENE)
out = scratch / "export.json"
subprocess.run([binary, "export", str(scene_path), "--out", str(out)], check=True)
grain = json.loads(out.read_text())["grains"][0]
check("clump2d export: the marked fields, in order, then elements", list(grain) == marked("export") + ["elements"],
      str(list(grain)))

if failures:
    print("python_grain_fields: %d FAILED: %s" % (len(failures), ", ".join(failures)))
    sys.exit(1)
print("python_grain_fields: ok")
