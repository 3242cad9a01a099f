"""Python control of a running scene (docs/python.md, Control): a wall driven at a velocity and
then by a stress servo, an engine parameter changed between steps, grains inserted and deleted,
VTK frames written, and velocity and position edits booked as user work in the energy ledger.
The ctest python_control_example runs this file as written; every section checks what it shows.

    PYTHONPATH=build/python /usr/bin/python3.11 docs/examples/python_control.py [OUT_DIR]
"""
import pathlib
import sys
import tempfile

import clump2d

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="clump2d_control_"))

# 30 discs (r = 5 mm) in a box of four walls, under gravity. No protocol is listed, so the script
# is the protocol: it drives the top wall, and it may insert and delete grains.
r = 0.005
scene = {
    "scene": {"name": "python-control", "density": 2000.0, "steps": 1_000_000},
    "wall": [{"name": "bottom", "point": [0.0, 0.0], "normal": [0.0, 1.0]},
             {"name": "left", "point": [0.0, 0.0], "normal": [1.0, 0.0]},
             {"name": "right", "point": [0.067, 0.0], "normal": [-1.0, 0.0]},
             {"name": "top", "point": [0.0, 0.06], "normal": [0.0, -1.0]}],
    "grain": [{"elements": [[0.006 + 0.011 * i, 0.006 + 0.011 * j, r]]} for i in range(6) for j in range(5)],
    "engine": [{"type": "verlet_collider"},
               {"type": "linear_spring", "kn": 1e6, "ks": 1e6, "mu": 0.3},
               {"type": "contact_dashpot", "zeta_n": 0.3, "zeta_t": 0.3},
               {"type": "gravity", "acceleration": [0.0, -9.81]},
               {"type": "leapfrog"},
               {"type": "critical_timestep", "safety": 0.5}],
}
sim = clump2d.Simulation(scene)
sim.step(2000)  # the discs settle

# --- 1. Drive a wall: a velocity, a position, and a stress target (a servo in a callback) ---
top = sim.wall("top")           # a clump2d.Wall; sim.walls() gives them all by name
top.velocity = (0.0, -0.02)     # m/s: the integrator moves the wall every step
sim.step(200)
assert abs(top.point[1] - (0.06 - 0.02 * 200 * sim.dt)) < 1e-12
top.velocity = (0.0, 0.0)
top.point = (0.0, 0.058)        # moved there at once (checked: finite, |x| <= 1e6 m)

width = 0.067                   # m, between the side walls
sigma = 2000.0                  # Pa: the stress target on the top wall
target = sigma * width          # N/m (per unit thickness)


def servo(s):
    # YADE's PyRunner servo: the wall's speed follows the force error, capped at 0.05 m/s.
    f = s.wall("top").force[1]  # N/m of the grains on the wall (along +y: pushing it up)
    v = max(-0.05, min(0.05, 0.05 * (f - target) / target))
    s.wall("top").velocity = (0.0, v)


servo_id = sim.add_callback(servo, every=10)
forces = []
sim.add_callback(lambda s: forces.append(s.wall("top").force[1]), every=50)
sim.step(20000)
held = sum(forces[-100:]) / 100
assert abs(held / target - 1.0) < 0.05, (held, target)
print("wall servo: top wall holds %.1f N/m against a target of %.1f N/m (sigma %.0f Pa)" % (held, target, sigma))
sim.remove_callback(servo_id)
top.velocity = (0.0, 0.0)

# --- 2. An engine parameter between steps, read as the scene reader reads it ---
sim.set_param("linear_spring", "mu", 0.1)  # by type, or by index: sim.set_param(1, "mu", 0.1)
assert sim.engines()[1]["params"]["mu"] == 0.1
try:
    sim.set_param("linear_spring", "mu", -0.5)  # out of bounds: refused, nothing changed
except clump2d.InputError as e:
    assert e.key == "engine[1].linear_spring.mu", e.key
    print("set_param refused:", e.key, e.reason)
sim.step(500)

# --- 3. Insert and delete grains ---
n = sim.summary()["grains"]
# A two-circle clump (world coordinates, m) dropped above the pile: refused if it overlapped a
# grain or a wall by more than max_overlap (0.1 x the smaller radius by default).
top.point = (0.0, 0.07)        # the lid lifted out of the way
new = sim.add_grain(circles=[[0.030, 0.058, 0.004], [0.036, 0.058, 0.004]], vy=-0.1)
assert new == n and sim.summary()["grains"] == n + 1
sim.step(1000)
sim.remove_grain(0)             # grain 0 goes with its contacts; later grains move down one index
assert sim.summary()["grains"] == n
sim.step(1000)

# --- 4. VTK frames from Python: a time series for ParaView ---
vtk = out / "vtk_series"
for _ in range(3):
    sim.write_vtk(str(vtk))     # appends a frame to vtk/vtk_<dataset>.pvd
    sim.step(100)
assert (vtk / "vtk_grains.pvd").read_text().count("<DataSet") == 3
print("write_vtk: 3 frames in", vtk)

# --- 5. Velocity and position edits are work put in from outside ---
# (This dashpot-damped pile already carries a ledger gap of a few % from its wall contacts, the
# same without any edit; the edits must not move it.)
before = sim.summary()["energy"]
g = sim.grains                  # numpy views; vx, vy, omega writeable
sim.set_grain(5, vx=g["vx"][5] + 0.05)   # checked (finite, below the tunnelling limit)
g["omega"][6] += 2.0                     # a write into a view is booked the same way
sim.set_grain(7, y=g["y"][7] + 0.0002)   # a position: the springs' energy is booked over the next step
sim.step(1000)
e = sim.summary()
assert e["valid"] and e["energy"]["user_work"] > before["user_work"], e
assert abs(e["energy"]["energy_error"] - before["energy_error"]) < 0.01, (e["energy"], before)
print("user work %.3g J/m; energy_error %.3g before the edits, %.3g after; valid %s" % (
    e["energy"]["user_work"], before["energy_error"], e["energy"]["energy_error"], e["valid"]))
print("python_control_example: ok")
