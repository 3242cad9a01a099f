#!/usr/bin/python3.11
"""Python control between steps (ctest python_control, label cli; docs/python.md, Control): each
case checks one promise of the docs, exactly where an exact value exists.
  - param_same_value: set_param with the value the engine has continues bit for bit (the engines
    rebuilt as a resume in memory);
  - param_kn_dt: kn and ks x 4 under critical_timestep halves dt; the springs' new energy is user work
    and the ledger balances;
  - teleport_work: a grain set into a wall at 5 % of its radius books 1/2 kn d^2 of user work over
    the next step and raises nothing (before the booking it tripped the blow-up guard);
  - wall_point_work: a wall moved into a grain books the same;
  - saved_after_edit: so does a Simulation resumed from a state saved after the edit, before the
    step that books it;
  - blow_up_still_caught: a scene that blows up still raises NumericalError with a position and a
    velocity edit after every step (each step's gap booked as the edit's: the tunnelling guard);
  - insert_large_radius: a grain with an element larger than any before is found in contact at the
    first step (the collider's range is set up again);
  - insert_shape: a grain of an assembly type placed where it does not overlap;
  - views_frozen: views taken before an insertion keep their values and become read-only;
  - vtk_frames: write_vtk's collection lists one frame per call, with one point per grain.

    test_python_control.py MODULE_DIR SCRATCH_DIR
"""
import math
import pathlib
import re
import sys

MODULE_DIR, SCRATCH = sys.argv[1], pathlib.Path(sys.argv[2])
sys.path.insert(0, MODULE_DIR)
import clump2d  # noqa: E402
import numpy as np  # noqa: E402

KN = 1e6
REST = {
    "scene": {"name": "rest", "density": 1000.0, "dt": 1e-5, "steps": 20000},
    "wall": [{"name": "bottom", "point": [0.0, 0.0], "normal": [0.0, 1.0]}],
    "grain": [{"elements": [[0.05, 0.2, 0.02]]}],
    "engine": [{"type": "verlet_collider"}, {"type": "linear_spring", "kn": KN, "ks": KN, "mu": 0.3},
               {"type": "leapfrog"}],
}
BOX = {
    "scene": {"name": "box", "density": 1000.0, "steps": 20000},
    "wall": [{"name": "bottom", "point": [0.0, 0.0], "normal": [0.0, 1.0]},
             {"name": "left", "point": [0.0, 0.0], "normal": [1.0, 0.0]}],
    "grain": [{"elements": [[0.02, 0.03, 0.015], [0.038, 0.03, 0.015]], "velocity": [0.2, 0.0]},
              {"elements": [[0.08, 0.02, 0.015], [0.095, 0.02, 0.015], [0.0875, 0.033, 0.015]]},
              {"elements": [[0.05, 0.08, 0.02]], "spin": 3.0}],
    "engine": [{"type": "verlet_collider"}, {"type": "linear_spring", "kn": KN, "ks": KN, "mu": 0.3},
               {"type": "gravity", "acceleration": [0.0, -9.81]}, {"type": "leapfrog"},
               {"type": "critical_timestep", "safety": 0.5, "interval": 100}],
}


def case_param_same_value():
    a = clump2d.Simulation(BOX)
    a.step(4000)
    b = clump2d.Simulation(BOX)
    b.step(2000)
    b.set_param("linear_spring", "kn", KN)
    b.set_param(4, "safety", 0.5)
    b.step(2000)
    for k in ("x", "y", "theta", "vx", "vy", "omega"):
        assert np.array_equal(a.grains[k], b.grains[k]), k
    assert a.dt == b.dt
    return "bit-identical after set_param of the same values"


def case_param_kn_dt():
    sim = clump2d.Simulation(BOX)
    sim.step(9000)
    dt = sim.dt
    sim.set_param(1, "kn", 4 * KN)
    sim.set_param(1, "ks", 4 * KN)
    assert abs(sim.dt / dt - 0.5) < 1e-12, (sim.dt, dt)
    sim.step(3000)
    s = sim.summary()
    # Unchanged, this bouncing box ends at energy_error 0.0064 (its collisions at safety 0.5): the
    # stiffer springs' collisions keep it at the same order.
    assert s["valid"] and abs(s["energy"]["energy_error"]) < 0.05, s["energy"]
    return "dt %.4g -> %.4g s; energy_error %.2g" % (dt, sim.dt, s["energy"]["energy_error"])


def overlap_work(sim):
    sim.step(1000)
    e = sim.summary()["energy"]
    d = 0.05 * 0.02
    work = 0.5 * KN * d * d
    assert abs(e["user_work"] - work) < 1e-6 * work, (e["user_work"], work)
    assert abs(e["energy_error"]) < 1e-4, e["energy_error"]
    return "user_work %.6g J/m (1/2 kn d^2 = %.6g), energy_error %.2g" % (e["user_work"], work, e["energy_error"])


def case_teleport_work():
    sim = clump2d.Simulation(REST)
    sim.step(10)
    sim.set_grain(0, y=0.02 - 0.05 * 0.02)  # 5 % of the radius into the bottom wall
    return overlap_work(sim)


def case_saved_after_edit():
    # Saved between the edit and the step that books it: the resumed Simulation books it.
    sim = clump2d.Simulation(REST)
    sim.step(10)
    sim.set_grain(0, y=0.02 - 0.05 * 0.02)
    path = SCRATCH / "edited.state"
    sim.save_state(str(path))
    return overlap_work(clump2d.Simulation(REST, state=str(path), state_with_engines=True))


def case_wall_point_work():
    sim = clump2d.Simulation(REST)
    sim.step(10)
    sim.wall("bottom").point = (0.0, 0.2 - 0.02 + 0.05 * 0.02)
    return overlap_work(sim)


def case_blow_up_still_caught():
    r, n = 0.01, 10
    ov = 1e-3 * r
    pitch, right = 2 * r - ov, 2 * r * n - ov * (n + 1)
    grains = [{"elements": [[r - ov + i * pitch, 0.0, r]]} for i in range(n)]
    safety = 1.5 / math.sqrt(2 * (1 + math.cos(math.pi / (n + 1))) / 4)
    scene = {"scene": {"name": "row", "density": 1000.0, "steps": 20000, "allow_initial_overlap": True,
                       "allow_unstable_dt": True},
             "wall": [{"name": "left", "point": [0.0, 0.0], "normal": [1.0, 0.0]},
                      {"name": "right", "point": [right, 0.0], "normal": [-1.0, 0.0]}],
             "grain": grains,
             "engine": [{"type": "verlet_collider"}, {"type": "linear_spring", "kn": 1e6, "ks": 1e5, "mu": 0.0},
                        {"type": "leapfrog"}, {"type": "critical_timestep", "safety": safety, "interval": 1}]}
    sim = clump2d.Simulation(scene)
    sim.set_grain(5, vx=0.002)

    def nudge(s):  # a position and a velocity edit every 200 steps
        g = s.grains
        s.set_grain(3, y=float(g["y"][3]) + 1e-7, vy=float(g["vy"][3]) * 0.5, max_overlap=0.5)
    sim.add_callback(nudge, every=1)
    try:
        sim.step(20000)
    except clump2d.NumericalError as e:
        assert "numerical blow-up" in str(e) and sim.steps_done > 2, (sim.steps_done, e)
        return "still raised at step %d: %s" % (sim.steps_done, str(e)[:70])
    raise AssertionError("the unstable scene ran 20000 steps with edits and raised nothing")


def case_insert_large_radius():
    # A row of 20 small discs: the collider bins them in cells of about one small diameter, so a
    # large disc put on one is out of reach of the old binning unless the collider is set up again.
    row = dict(REST, grain=[{"elements": [[0.01 + 0.02 * i, 0.2, 0.005]]} for i in range(20)])
    sim = clump2d.Simulation(row)
    sim.step(10)
    big = 0.05
    i = sim.add_grain(circles=[[0.01 + 0.02 * 10, 0.2 + 0.005 + big - 0.0003, big]])
    sim.step(1)
    c = sim.contacts()
    assert list(zip(c["grain_a"], c["grain_b"])) == [(10, i)], list(zip(c["grain_a"], c["grain_b"]))
    sim.step(2000)
    assert sim.summary()["valid"]
    return "contact with the larger grain found at the first step"


def case_insert_shape():
    scene = {"scene": {"name": "shape", "density": 2000.0, "steps": 10000},
             "cell": {"periodic": True},
             "assembly": {"series": "high", "count": 6, "solid_fraction": 0.2, "seed": 1, "boundary": "periodic",
                          "gsd": [[10.0, 0.0], [20.0, 100.0]]},
             "engine": [{"type": "verlet_collider"}, {"type": "linear_spring", "kn": 1e7, "ks": 1e7, "mu": 0.3},
                        {"type": "leapfrog"}, {"type": "critical_timestep", "safety": 0.5}]}
    sim = clump2d.Simulation(scene)
    sim.step(10)
    h = sim.state()["cell"]["h"]
    name = sim.state()["grain_type_names"][0]
    placed = None
    for fx in np.linspace(0.05, 0.95, 10):
        for fy in np.linspace(0.05, 0.95, 10):
            try:
                placed = sim.add_grain(shape=name, x=fx * h[0][0], y=fy * h[1][1], angle=0.3, max_overlap=0.0)
                break
            except ValueError as e:
                assert "overlaps" in str(e), e
        if placed is not None:
            break
    assert placed == 6 and sim.grains["type"][6] == 0, placed
    st = sim.state()
    assert st["grains"]["element_count"][6] == st["grains"]["element_count"][list(st["grains"]["type"]).index(0)]
    sim.step(500)
    assert sim.summary()["valid"]
    return "grain type 0 (%s) placed as grain %d" % (name, placed)


def case_views_frozen():
    sim = clump2d.Simulation(REST)
    sim.step(10)
    old = sim.grains
    x0 = old["x"].copy()
    sim.add_grain(circles=[[0.3, 0.3, 0.01]], vx=0.1)
    assert np.array_equal(old["x"], x0) and len(old["x"]) == 1
    try:
        old["vx"][0] = 1.0
        raise AssertionError("a view taken before the insertion stayed writeable")
    except ValueError:
        pass
    new = sim.grains
    assert len(new["x"]) == 2 and new["vx"][1] == 0.1
    new["vx"][1] = 0.2  # the new views write into the scene
    sim.step(10)
    assert abs(sim.state()["grains"]["vx"][1] - 0.2) < 1e-12
    del new
    sim.remove_grain(1)
    assert len(sim.grains["x"]) == 1
    return "old views frozen and read-only; new ones live"


def case_vtk_frames():
    sim = clump2d.Simulation(BOX)
    out = SCRATCH / "vtk_frames"
    for _ in range(4):
        sim.write_vtk(str(out))
        sim.step(250)
    pvd = (out / "vtk_grains.pvd").read_text()
    steps = re.findall(r'file="vtk/grains_(\d+)\.vtp"', pvd)
    assert [int(s) for s in steps] == [0, 250, 500, 750], steps
    frame = (out / "vtk" / ("grains_%012d.vtp" % 750)).read_bytes().decode("latin-1")
    assert 'NumberOfPoints="3"' in frame, frame[:300]
    return "4 frames, steps %s" % steps


CASES = {name[5:]: fn for name, fn in sorted(globals().items()) if name.startswith("case_")}


def main():
    SCRATCH.mkdir(parents=True, exist_ok=True)
    failed = []
    for name, fn in CASES.items():
        try:
            print("%-22s ok %s" % (name, fn()))
        except Exception as e:  # noqa: BLE001 -- each case reports its own failure
            print("%-22s FAILED %s: %s" % (name, type(e).__name__, e))
            failed.append(name)
    print("python_control: %s" % ("FAILED: " + ", ".join(failed) if failed else "ok"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
