#!/usr/bin/python3.11
"""The Python API (ctest python_api; docs/python.md):
  - read_scene and Simulation take a path, a TOML string or a dict: the three give the same scene,
    and a string or dict with the file's text has the file's case_sha256;
  - a dict scene stepped in Python ends in the state `clump2d run` writes for its scene_toml text,
    byte for byte (the same engine, the same steps), and run() returns its summaries as a dict;
  - callbacks run on their steps (every=N, as a PyRunner), can be removed, may not step, and an
    exception in one stops the stepping and comes through;
  - grains and elements are numpy views: they follow the scene without a new call, positions are
    read-only, velocities writeable (and used at the next step); fx, fy are the last step's forces,
    equal to the contacts' forces plus m g (the contact network of contacts());
  - errors are clump2d.InputError with file, key and reason, for a dict, a string and a file;
  - a biaxial protocol stops the stepping (stopped, stop_reason) and summary() carries its stages.

    test_python_api.py MODULE_DIR CLUMP2D_BINARY SCRATCH_DIR
"""
import os
import pathlib
import subprocess
import sys

import numpy as np

import clump2d  # the module's directory (argv[1]) on PYTHONPATH: tests/scripts.cmake

binary, scratch = sys.argv[2], pathlib.Path(sys.argv[3])
scratch.mkdir(parents=True, exist_ok=True)
REPO = pathlib.Path(__file__).resolve().parents[2]
failures = []


def check(name, ok, detail=""):
    print("%-64s %s %s" % (name, "ok" if ok else "FAILED", detail))
    if not ok:
        failures.append(name)


def raises(fn, kind):
    try:
        fn()
    except kind as e:
        return e
    return None


# A small wall box under gravity: two clumps and a disc, built as a dict (numpy arrays accepted).
SCENE = {
    "scene": {"name": "python-box", "density": 1000.0, "dt": 1e-5, "steps": 20000, "output_interval": 1000},
    "wall": [{"name": "bottom", "point": [0.0, 0.0], "normal": [0.0, 1.0]},
             {"name": "left", "point": [0.0, 0.0], "normal": [1.0, 0.0]}],
    "grain": [{"elements": [[0.02, 0.03, 0.015], [0.038, 0.03, 0.015]], "velocity": [0.2, 0.0]},
              {"elements": np.array([[0.08, 0.02, 0.015], [0.095, 0.02, 0.015], [0.0875, 0.033, 0.015]])},
              {"elements": [[0.05, 0.08, 0.02]], "spin": 3.0}],
    "engine": [{"type": "verlet_collider"},
               {"type": "linear_spring", "kn": 1e6, "ks": 1e6, "mu": 0.3},
               {"type": "gravity", "acceleration": [0.0, -9.81]},
               {"type": "leapfrog"}],
}

# 1. Three sources, one scene.
text = clump2d.scene_toml(SCENE)
path = scratch / "box.toml"
path.write_text(text)
a, b, c = clump2d.read_scene(SCENE), clump2d.read_scene(text), clump2d.read_scene(str(path))
d = clump2d.read_scene(path)  # os.PathLike
same = all(np.array_equal(x["grains"][k], a["grains"][k]) for x in (b, c, d) for k in ("x", "y", "mass", "inertia"))
check("dict, TOML string, path and PathLike give the same grains", same)
check("a string or dict scene hashes as its text (case_sha256)",
      a["case_sha256"] == b["case_sha256"] == c["case_sha256"], a["case_sha256"][:12])

# 2. Stepped in Python = `clump2d run` on the same text.
sim = clump2d.Simulation(SCENE)
sim.step(SCENE["scene"]["steps"])
sim.save_state(str(scratch / "python.state"))
out = scratch / "cli"
p = subprocess.run([binary, "run", str(path), "--out", str(out), "--quiet"], capture_output=True, text=True)
check("clump2d run on scene_toml(dict) exits 0", p.returncode == 0, p.stderr[-200:])
check("Simulation.step(n) ends in the CLI's final state, byte for byte",
      (out / "state_0_run.state").read_bytes() == (scratch / "python.state").read_bytes())
r = clump2d.run(SCENE, steps=3000, interval=1000)
check("run() rows every interval plus the initial one", list(r["step"]) == [0, 1000, 2000, 3000], str(list(r["step"])))
check("run() engine_summaries is a dict", isinstance(r["engine_summaries"], dict))

# 3. Callbacks.
sim = clump2d.Simulation(SCENE)
seen, other = [], []
cid = sim.add_callback(lambda s: seen.append(s.steps_done), every=250)
sim.add_callback(lambda s: other.append(s.steps_done), every=400)
sim.step(1000)
check("callbacks on every multiple of `every`", seen == [250, 500, 750, 1000] and other == [400, 800], "%s %s" % (seen, other))
sim.remove_callback(cid)
sim.step(500)
check("a removed callback is not called", seen == [250, 500, 750, 1000] and other == [400, 800, 1200], str(other))


def boom(s):
    raise KeyError("stop here")


sim.add_callback(boom, every=100)
e = raises(lambda: sim.step(1000), KeyError)
check("an exception in a callback stops at its step and comes through", e is not None and sim.steps_done == 1600,
      "at step %d" % sim.steps_done)
sim2 = clump2d.Simulation(SCENE)
sim2.add_callback(lambda s: s.step(1), every=10)
check("a callback may not step", raises(lambda: sim2.step(20), RuntimeError) is not None)
check("step(-1) is refused", raises(lambda: sim2.step(-1), ValueError) is not None)

# 4. Views and forces.
sim = clump2d.Simulation(SCENE)
g, el = sim.grains, sim.elements
y0 = g["y"].copy()
sim.step(15000)  # 0.15 s: the grains have landed
check("grain views follow the scene (no new call)", not np.array_equal(g["y"], y0) and np.array_equal(g["y"], sim.grains["y"]))
fresh = sim.state()["elements"]  # copies made now
check("element views follow the scene", np.array_equal(el["x"], fresh["x"]) and np.array_equal(el["y"], fresh["y"]))
check("positions are read-only", raises(lambda: g["x"].__setitem__(0, 1.0), ValueError) is not None)
c = sim.contacts()
for _ in range(200):  # the grains bounce (no damping): a step with contacts
    if len(c["fn"]) >= 2:
        break
    sim.step(50)
    c = sim.contacts()
total = np.outer(g["mass"], [0.0, -9.81])
for i in range(len(c["fn"])):
    f = c["fn"][i] * c["normal"][i] + c["fs"][i] * np.array([-c["normal"][i][1], c["normal"][i][0]])
    if c["wall"][i] >= 0:
        total[c["grain_a"][i]] += f
    else:
        total[c["grain_b"][i]] += f
        total[c["grain_a"][i]] -= f
force = np.stack([g["fx"], g["fy"]], axis=1)
worst = np.abs(total - force).max() / np.abs(force).max()
check("fx, fy = the contacts' forces + m g (contacts())", len(c["fn"]) > 0 and worst < 1e-3,
      "%d contacts, worst %.2g relative (normals one step apart)" % (len(c["fn"]), worst))
x_before = g["x"][2]
g["vx"][2] = 0.5  # m/s, the disc
g["omega"][2] = 0.0
sim.step(1)
check("a velocity written through the view is used at the next step",
      abs((g["x"][2] - x_before) / sim.dt - 0.5) < 1e-3, "dx/dt %.6f m/s" % ((g["x"][2] - x_before) / sim.dt))
row = sim.observe()
check("observe() is a dict of the series columns", set(clump2d.series_columns()) - {"energy_error"} <= set(row), "")

# 5. Errors.
bad = dict(SCENE, engine=[{"type": "linear_spring", "kn": -1.0}])
e = raises(lambda: clump2d.Simulation(bad), clump2d.InputError)
check("dict: InputError(file '<dict>', key, reason)", e is not None and e.file == "<dict>" and "kn" in e.key and
      "bounds" in e.reason, repr((e.file, e.key, e.reason)) if e else "no error")
e = raises(lambda: clump2d.read_scene({"scene": {"steps": None}}), clump2d.InputError)
check("dict: None is refused with its key", e is not None and e.key == "scene.steps", repr(e.key) if e else "")
e = raises(lambda: clump2d.read_scene("[scene]\nsteps = 10\nbogus = 1\n"), clump2d.InputError)
check("TOML string: InputError names '<TOML string>' and the key", e is not None and e.file == "<TOML string>" and
      "bogus" in e.key, repr((e.file, e.key)) if e else "")
e = raises(lambda: clump2d.read_scene(str(scratch / "missing.toml")), clump2d.InputError)
check("a missing file: InputError with its path", e is not None and e.file.endswith("missing.toml"), repr(e.file) if e else "")
check("InputError is a ValueError", issubclass(clump2d.InputError, ValueError))

# 6. A protocol stops the stepping; summary() carries its stages.
bx = (REPO / "cases/tests/stability/sigma0_4MPa.toml").read_text().replace("shear_strain = 0.1", "shear_strain = 0.02")
sim = clump2d.Simulation(bx)
while not sim.stopped:
    sim.step(50000)
s = sim.summary()
check("a protocol stops step(): stopped, stop_reason", sim.stopped and "shear_strain" in sim.stop_reason, sim.stop_reason)
check("summary() has the stages, valid and the counts",
      isinstance(s, dict) and len(s.get("stages", [])) == 4 and s["valid"] and s["grains"] == 36, str(sorted(s))[:120])

print("python_api: %s" % ("FAILED: " + ", ".join(failures) if failures else "ok"))
sys.exit(1 if failures else 0)
