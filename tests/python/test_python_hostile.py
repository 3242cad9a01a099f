#!/usr/bin/python3.11
"""The hostile corpus of the Python module (ctest python_hostile, label stability; issue 30 items
2 and 4; docs/python.md, Limits, Threads and Failures). Each row runs in its own interpreter, so a
row that crashes it (a segfault, as a cyclic dict did) is reported as that row's failure and the
others still run:
  - dict_cycle, list_cycle: a dict or list that holds itself raises InputError naming the key;
  - dict_deep, list_deep: a dict or list nested 1e5 deep raises InputError (nesting limit 64);
  - int_beyond_int64: 2**64 and -2**63 - 1 as scene values raise InputError with the key;
  - threads_hammer: a second thread calls state(), summary(), observe(), contacts(), walls(), the
    properties and reads the views while step() runs, and a third thread steps too: no crash, every
    state() is a state between two step() calls, and the step counts add up;
  - failed_simulation: after a NumericalError, summary() says invalid with the failure, and step(),
    run() and save_state() raise NumericalError naming it (no file written);
  - view_write_work: 0.1 m/s written into a scene at rest raises nothing and books 0.5 m v^2 of
    user work, exactly; writes into a loaded, moving scene (in a callback) keep the ledger balanced;
    a state saved after such writes resumes balanced;
  - step_counts: step(2**63 - 1) after 10 steps, run(steps=2**63 - 1), step(-1), step(2**64) raise
    ValueError with nothing done; a large count that fits is accepted and steps.
  - control_non_finite: NaN and inf positions, velocities, wall points and circles (set_grain,
    Wall.point, Wall.velocity, add_grain) raise ValueError and change nothing; a NaN or inf written
    into a velocity view is refused by the next step (ValueError, nothing stepped, not failed);
  - control_delete: a grain deleted twice (the second index out of range), the last grain, a
    deletion or insertion from inside a callback: refused with the scene unchanged;
  - control_insert_huge: 1e7 circles in one add_grain, and a 1e7-grain loop cut by the refusal of
    the first overlapping grain, return at once;
  - control_wall_param: a wall index out of range (IndexError), an unknown wall (KeyError), a
    parameter out of bounds, unknown, of the wrong type or refused by a setup (InputError naming
    engine[i].type.key): the engines as they were, the run bit-identical to one never edited;
  - control_vtk_targets: write_vtk into a directory whose .pvd or frame is a FIFO or a dangling
    link, or that is itself a link: InputError, the FIFO and links left as they were.

    test_python_hostile.py MODULE_DIR SCRATCH_DIR [ROW]
"""
import os
import pathlib
import subprocess
import sys
import threading

MODULE_DIR, SCRATCH = sys.argv[1], pathlib.Path(sys.argv[2])

# A disc at rest far from the one wall: nothing acts on it.
REST = {
    "scene": {"name": "rest", "density": 1000.0, "dt": 1e-5, "steps": 20000, "output_interval": 1000},
    "wall": [{"name": "bottom", "point": [0.0, 0.0], "normal": [0.0, 1.0]}],
    "grain": [{"elements": [[0.05, 0.2, 0.02]]}],
    "engine": [{"type": "verlet_collider"}, {"type": "linear_spring", "kn": 1e6, "ks": 1e6, "mu": 0.3},
               {"type": "leapfrog"}],
}
# Two clumps and a disc that fall into a wall corner and bounce (tests/python/test_python_api.py).
BOX = {
    "scene": {"name": "box", "density": 1000.0, "dt": 1e-5, "steps": 20000, "output_interval": 1000},
    "wall": [{"name": "bottom", "point": [0.0, 0.0], "normal": [0.0, 1.0]},
             {"name": "left", "point": [0.0, 0.0], "normal": [1.0, 0.0]}],
    "grain": [{"elements": [[0.02, 0.03, 0.015], [0.038, 0.03, 0.015]], "velocity": [0.2, 0.0]},
              {"elements": [[0.08, 0.02, 0.015], [0.095, 0.02, 0.015], [0.0875, 0.033, 0.015]]},
              {"elements": [[0.05, 0.08, 0.02]], "spin": 3.0}],
    "engine": [{"type": "verlet_collider"}, {"type": "linear_spring", "kn": 1e6, "ks": 1e6, "mu": 0.3},
               {"type": "gravity", "acceleration": [0.0, -9.81]}, {"type": "leapfrog"}],
}


def blow_up_scene():
    """The row of tests/python/test_module_guards.py: ten pre-compressed discs between walls at
    1.5 x the critical timestep; it blows up within 20000 steps."""
    import math
    r, n = 0.01, 10
    ov = 1e-3 * r
    pitch, right = 2 * r - ov, 2 * r * n - ov * (n + 1)
    grains = [{"elements": [[r - ov + i * pitch, 0.0, r]]} for i in range(n)]
    grains[n // 2]["velocity"] = [0.002, 0.0]
    safety = 1.5 / math.sqrt(2 * (1 + math.cos(math.pi / (n + 1))) / 4)
    return {"scene": {"name": "row", "density": 1000.0, "steps": 20000, "output_interval": 1000000,
                      "allow_initial_overlap": True, "allow_unstable_dt": True, "snapshots": False},
            "wall": [{"name": "left", "point": [0.0, 0.0], "normal": [1.0, 0.0]},
                     {"name": "right", "point": [right, 0.0], "normal": [-1.0, 0.0]}],
            "grain": grains,
            "engine": [{"type": "verlet_collider"}, {"type": "linear_spring", "kn": 1e6, "ks": 1e5, "mu": 0.0},
                       {"type": "leapfrog"}, {"type": "critical_timestep", "safety": safety, "interval": 1}]}


def expect_raise(fn, kind, *words):
    """fn() must raise `kind` with every word in its message; returns the exception."""
    try:
        fn()
    except kind as e:
        missing = [w for w in words if w not in str(e)]
        assert not missing, "%s raised without %s: %s" % (kind.__name__, missing, e)
        return e
    except Exception as e:  # noqa: BLE001 -- the wrong kind is the failure being reported
        raise AssertionError("raised %s instead of %s: %s" % (type(e).__name__, kind.__name__, e))
    raise AssertionError("did not raise %s" % kind.__name__)


def row_dict_cycle(clump2d):
    d = {k: dict(v) if isinstance(v, dict) else v for k, v in REST.items()}
    d["scene"]["me"] = d
    e = expect_raise(lambda: clump2d.read_scene(d), clump2d.InputError, "cycle")
    assert e.key == "scene.me", e.key
    expect_raise(lambda: clump2d.Simulation(d), clump2d.InputError, "cycle")
    return e


def row_list_cycle(clump2d):
    elements = [[0.05, 0.2, 0.02]]
    elements.append(elements)
    d = dict(REST, grain=[{"elements": elements}])
    e = expect_raise(lambda: clump2d.scene_toml(d), clump2d.InputError, "cycle")
    assert e.key == "grain[0].elements[1]", e.key
    return e


def nested(kind, depth):
    v = 1.0
    for _ in range(depth):
        v = {"a": v} if kind is dict else [v]
    return v


def row_dict_deep(clump2d):
    d = dict(REST, scene=dict(REST["scene"], deep=nested(dict, 100000)))
    e = expect_raise(lambda: clump2d.read_scene(d), clump2d.InputError, "nested deeper than 64")
    assert e.key.startswith("scene.deep.a.a"), e.key[:40]
    # Within the limit the value reaches the reader, which names the key it does not know.
    ok = dict(REST, scene=dict(REST["scene"], deep=nested(dict, 50)))
    expect_raise(lambda: clump2d.read_scene(ok), clump2d.InputError, "deep")
    return e


def row_list_deep(clump2d):
    d = dict(REST, grain=[{"elements": nested(list, 100000)}])
    return expect_raise(lambda: clump2d.read_scene(d), clump2d.InputError, "nested deeper than 64")


def row_int_beyond_int64(clump2d):
    for value in (2**64, -2**63 - 1):
        d = dict(REST, scene=dict(REST["scene"], steps=value))
        e = expect_raise(lambda: clump2d.read_scene(d), clump2d.InputError, str(value), "64-bit")
        assert e.key == "scene.steps", e.key
    # The largest integer a scene holds still reaches the reader, which judges it by the key's bounds.
    d = dict(REST, scene=dict(REST["scene"], steps=2**63 - 1))
    inside = expect_raise(lambda: clump2d.read_scene(d), clump2d.InputError, "out of bounds")
    assert "64-bit" not in str(inside), inside
    return e


def row_threads_hammer(clump2d):
    sim = clump2d.Simulation(BOX)
    views = sim.grains
    chunk, calls, main_calls = 1000, 240, 0  # chunks long enough for the other threads to call in mid-step
    done = threading.Event()
    seen, errors = [], []

    def hammer():
        try:
            while not done.is_set():
                st = sim.state()
                seen.append(st["step"])
                s = sim.summary()
                assert s["valid"] and s["steps"] % chunk == 0, s["steps"]
                sim.observe()
                sim.contacts()
                sim.walls()
                assert sim.wall("bottom").point == (0.0, 0.0) and len(sim.engines()) == 4
                assert sim.steps_done % chunk == 0 and sim.stage == "run" and sim.stop_reason == ""
                float(views["x"].sum() + views["vy"].sum())  # a view read mid-step: any value, no crash
        except Exception as e:  # noqa: BLE001 -- reported by the main thread
            errors.append(repr(e))

    def stepper():
        try:
            for _ in range(calls // 3):
                sim.step(chunk)
        except Exception as e:  # noqa: BLE001
            errors.append(repr(e))

    threads = [threading.Thread(target=hammer), threading.Thread(target=stepper)]
    for t in threads:
        t.start()
    try:
        for _ in range(calls):
            sim.step(chunk)
            main_calls += 1
    except Exception as e:  # noqa: BLE001
        errors.append(repr(e))
    threads[1].join()
    done.set()
    threads[0].join()
    torn = [s for s in seen if s % chunk]
    assert not errors and not torn, "errors in the threads: %s; state() saw the scene mid-step at steps %s" % (
        errors[:3], torn[:5])
    expected = (main_calls + calls // 3) * chunk
    assert sim.steps_done == expected, (sim.steps_done, expected)
    assert len(seen) >= 10, "the second thread got in %d times only" % len(seen)
    return "%d step() calls in two threads, %d state() calls in a third, all between steps" % (
        main_calls + calls // 3, len(seen))


def row_failed_simulation(clump2d):
    sim = clump2d.Simulation(blow_up_scene())
    failure = expect_raise(lambda: sim.step(20000), clump2d.NumericalError, "numerical blow-up")
    s = sim.summary()
    assert s["valid"] is False and s["invalid_reasons"][:1] == [str(failure)], \
        "summary() after a NumericalError: valid %s, invalid_reasons %s" % (s["valid"], s["invalid_reasons"])
    assert s["stop_reason"] == "numerical failure" and s["failure"] == str(failure), s["stop_reason"]
    steps = sim.steps_done
    expect_raise(lambda: sim.step(1), clump2d.NumericalError, "failed earlier", "numerical blow-up at step %d" % steps)
    expect_raise(lambda: sim.run(steps=10), clump2d.NumericalError, "failed earlier")
    target = SCRATCH / "failed.state"
    target.unlink(missing_ok=True)
    expect_raise(lambda: sim.save_state(str(target)), clump2d.NumericalError, "failed earlier")
    assert not target.exists(), "save_state wrote the failed state"
    assert sim.steps_done == steps
    return "summary invalid (%s); step, run, save_state refused" % s["invalid_reasons"][0][:60]


def row_energy_ledger_verdict(clump2d):
    # The hostile corpus' pile of spinning discs at mu_r 10, kr_factor 1e4 and a fixed dt stable for
    # the contact springs but not the moment spring: friction dissipates ~200 x the energy put in.
    # summary.json marks it invalid (exit 4); summary() from Python must say the same.
    scene = pathlib.Path(__file__).resolve().parents[2] / "cases" / "tests" / "hostile" / "rolling_stiff_fixed_dt.toml"
    sim = clump2d.Simulation(str(scene))
    sim.run()
    s = sim.summary()
    reasons = " ".join(s["invalid_reasons"])
    assert s["valid"] is False and "energy ledger: friction_dissipation reached" in reasons, \
        "summary() of a run whose friction dissipated more than was put in: valid %s, invalid_reasons %s" % (
            s["valid"], s["invalid_reasons"])
    return "summary invalid: %s" % reasons[:80]


def row_interrupt_step(clump2d):
    # Ctrl-C during a long step(n): the GIL is released while C++ steps, so the KeyboardInterrupt
    # used to arrive only after all n steps (8.7 s for 2e6 steps). It must stop the call between two
    # steps, leave a Simulation that can go on, and lose nothing.
    import signal
    import time
    sim = clump2d.Simulation({"scene": {"name": "interrupt", "steps": 10, "dt": 1e-6, "snapshots": False},
                              "grain": [{"elements": [[0.0, 0.0, 0.01]], "velocity": [0.1, 0.0]},
                                        {"elements": [[0.05, 0.0, 0.01]]}],
                              "engine": [{"type": "verlet_collider"},
                                         {"type": "linear_spring", "kn": 1e6, "ks": 1e6, "mu": 0.5},
                                         {"type": "leapfrog"}]})
    threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    t0 = time.time()
    try:
        sim.step(10**9)
        raise AssertionError("step(1e9) ran to its end through a SIGINT")
    except KeyboardInterrupt:
        pass
    took = time.time() - t0
    done = sim.steps_done
    assert took < 5.0 and 0 < done < 10**9, "KeyboardInterrupt after %.1f s at step %d" % (took, done)
    sim.step(10)  # still a Simulation that steps
    assert sim.steps_done == done + 10
    return "interrupted after %.2f s at step %d" % (took, done)


def row_save_state_non_finite(clump2d):
    # A NaN written into a view: save_state wrote a file its own loader then refused.
    sim = clump2d.Simulation({"scene": {"name": "nan", "steps": 10, "dt": 1e-6, "snapshots": False},
                              "grain": [{"elements": [[0.0, 0.0, 0.01]]}, {"elements": [[0.05, 0.0, 0.01]]}],
                              "engine": [{"type": "verlet_collider"},
                                         {"type": "linear_spring", "kn": 1e6, "ks": 1e6, "mu": 0.5},
                                         {"type": "leapfrog"}]})
    sim.step(1)
    sim.grains["vx"][1] = float("nan")
    target = SCRATCH / "nan.state"
    target.unlink(missing_ok=True)
    expect_raise(lambda: sim.save_state(str(target)), clump2d.NumericalError, "grain 1's vx", "non-finite")
    assert not target.exists(), "save_state wrote a state with a NaN velocity"
    return "refused, nothing written"


def row_view_write_work(clump2d):
    sim = clump2d.Simulation(REST)
    sim.step(10)
    g = sim.grains
    g["vx"][0] = 0.1  # m/s into a scene at rest
    sim.step(10)     # raised "numerical blow-up ... the timestep is too large" before the work was booked
    e = sim.summary()["energy"]
    work = 0.5 * g["mass"][0] * 0.1**2
    assert abs(e["user_work"] - work) <= 1e-15 * work, (e["user_work"], work)
    assert abs(e["energy_error"]) < 1e-12, e["energy_error"]
    row = sim.observe()
    assert row["user_work"] == e["user_work"] and abs(row["energy_error"]) < 1e-12, row["energy_error"]

    # A loaded, moving scene: a callback slows and spins the grains every 500 steps while they
    # bounce in the corner; the ledger must balance as tightly as it does without the writes.
    def run_box(write):
        sim = clump2d.Simulation(BOX)
        if write:
            def edit(s):
                v = s.grains
                v["vx"][:] *= 0.5
                v["omega"][2] += 1.0
            sim.add_callback(edit, every=500)
        r = sim.run(steps=15000, interval=100)
        return sim, max(abs(x) for x in r["energy_error"]), r
    _, plain, _ = run_box(False)
    sim, edited, r = run_box(True)
    assert r["user_work"][-1] != 0.0
    assert edited < max(10 * plain, 1e-4), "|energy_error| %.3g with the edits, %.3g without" % (edited, plain)
    # Saved and resumed with the engines: the work is in the file's initial energy, still balanced.
    path = SCRATCH / "edited.state"
    sim.save_state(str(path))
    resumed = clump2d.Simulation(BOX, state=str(path), state_with_engines=True)
    resumed.step(1000)
    after = resumed.summary()["energy"]["energy_error"]
    assert abs(after) < max(10 * plain, 1e-4), "energy_error %.3g after resuming the saved state" % after
    return "0.1 m/s books %.6g J/m (0.5 m v^2 %.6g); box with edits: |energy_error| <= %.2g (without: %.2g), " \
           "resumed %.2g" % (e["user_work"], work, edited, plain, abs(after))


def row_step_counts(clump2d):
    sim = clump2d.Simulation(REST)
    sim.step(10)
    expect_raise(lambda: sim.step(2**63 - 1), ValueError, "64-bit step counter", "9223372036854775797")
    expect_raise(lambda: sim.run(steps=2**63 - 1), ValueError, "64-bit step counter")
    expect_raise(lambda: sim.step(-1), ValueError, ">= 0")
    expect_raise(lambda: sim.run(steps=-2), ValueError, "-1 for the scene's step limit")
    expect_raise(lambda: sim.step(2**64), ValueError, "does not fit")
    expect_raise(lambda: sim.run(steps=10, interval=-5), ValueError, "interval")
    assert sim.steps_done == 10, sim.steps_done

    class Enough(Exception):
        pass

    def stop(s):
        if s.steps_done >= 30:
            raise Enough()
    sim.add_callback(stop, every=10)
    expect_raise(lambda: sim.step(2**63 - 1 - 10), Enough)  # fits exactly: accepted, and it steps
    assert sim.steps_done == 30, sim.steps_done
    huge = sim.add_callback(lambda s: None, every=2**62)  # a period that large does not overflow
    sim.remove_callback(huge)
    return "refused with nothing done; 2**63 - 11 steps accepted"


def row_control_non_finite(clump2d):
    import math
    import numpy as np
    sim = clump2d.Simulation(BOX)
    sim.step(100)
    before = sim.state()
    for bad in (float("nan"), float("inf"), -float("inf")):
        for field in ("x", "y", "theta", "vx", "omega"):
            expect_raise(lambda: sim.set_grain(1, **{field: bad}), ValueError, "grain 1 " + field, "not finite")
        expect_raise(lambda: setattr(sim.wall("left"), "point", (bad, 0.0)), ValueError, "not finite")
        expect_raise(lambda: setattr(sim.wall(0), "velocity", (0.0, bad)), ValueError, "not finite")
        expect_raise(lambda: sim.add_grain(circles=[[0.2, 0.2, bad]]), ValueError, "circles[0]")
    expect_raise(lambda: sim.set_grain(1, x=2e6), ValueError, "beyond")
    after = sim.state()
    for k in ("x", "y", "theta", "vx", "vy", "omega"):
        assert np.array_equal(before["grains"][k], after["grains"][k]), k
    assert before["walls"] == after["walls"]
    sim.step(100)
    assert sim.summary()["valid"]
    # Written into a writeable view: refused by the next step, nothing stepped, the Simulation
    # not failed (it used to blow up on the NaN and stay failed).
    g = sim.grains
    for bad in (float("nan"), float("inf")):
        keep = float(g["omega"][2])
        g["omega"][2] = bad
        steps = sim.steps_done
        expect_raise(lambda: sim.step(10), ValueError, "grain 2's omega", "nothing stepped")
        assert sim.steps_done == steps and math.isfinite(sim.summary()["energy"]["user_work"])
        g["omega"][2] = keep
    sim.step(100)
    assert sim.summary()["valid"]
    return "NaN/inf refused in set_grain, Wall.point, Wall.velocity, add_grain and the views; state unchanged"


def row_control_delete(clump2d):
    sim = clump2d.Simulation(BOX)
    sim.step(100)
    sim.remove_grain(2)
    expect_raise(lambda: sim.remove_grain(2), IndexError, "out of range", "2 grains")  # deleted twice
    sim.remove_grain(0)
    expect_raise(lambda: sim.remove_grain(0), ValueError, "last grain")

    def delete_in_callback(s):
        s.remove_grain(0)
    sim2 = clump2d.Simulation(BOX)
    sim2.add_callback(delete_in_callback, every=10)
    expect_raise(lambda: sim2.step(100), RuntimeError, "not from inside a callback")
    assert sim2.summary()["grains"] == 3 and sim2.steps_done == 10, sim2.summary()["grains"]
    sim3 = clump2d.Simulation(BOX)
    sim3.add_callback(lambda s: s.add_grain(circles=[[0.3, 0.3, 0.01]]), every=10)
    expect_raise(lambda: sim3.step(100), RuntimeError, "not from inside a callback")
    # The contacts of a deleted grain go with it: at step 10000 grain 1 of BOX touches grain 0 and
    # the bottom wall, and grain 2 touches nothing.
    sim4 = clump2d.Simulation(BOX)
    sim4.step(10000)
    c = sim4.contacts()
    assert sorted(zip(c["grain_a"], c["grain_b"])) == [(0, 1), (1, -1), (1, -1)], list(zip(c["grain_a"], c["grain_b"]))
    sim4.remove_grain(1)
    c = sim4.contacts()
    assert len(c["fn"]) == 0 and sim4.summary()["grains"] == 2, list(zip(c["grain_a"], c["grain_b"]))
    sim4.step(1000)
    assert sim4.summary()["valid"]
    return "second delete IndexError, last grain refused, callback edits RuntimeError, contacts gone"


def row_control_insert_huge(clump2d):
    import time
    sim = clump2d.Simulation(REST)
    sim.step(10)
    t0 = time.time()
    expect_raise(lambda: sim.add_grain(circles=[[0.0, 0.0, 0.01]] * 10**7), ValueError, "above the limit of 2000")
    n = 0
    try:
        for i in range(10**7):  # the second disc overlaps the first: refused at once
            sim.add_grain(circles=[[0.5, 0.5, 0.01]])
            n += 1
    except ValueError as e:
        assert "overlaps grain" in str(e), e
    took = time.time() - t0
    assert n == 1 and sim.summary()["grains"] == 2 and took < 5.0, (n, took)
    sim.step(10)
    return "1e7 circles refused; loop stopped at the first overlap after %.2f s" % took


def row_control_wall_param(clump2d):
    import numpy as np
    sim = clump2d.Simulation(BOX)
    sim.step(1000)
    expect_raise(lambda: sim.wall(2), IndexError, "out of range", "2 walls")
    expect_raise(lambda: sim.wall(-3), IndexError, "out of range")
    expect_raise(lambda: sim.wall("top"), KeyError, "bottom, left")
    e = expect_raise(lambda: sim.set_param("linear_spring", "mu", 1e9), clump2d.InputError, "out of bounds")
    assert e.key == "engine[1].linear_spring.mu", e.key
    e = expect_raise(lambda: sim.set_param(1, "kn", "stiff"), clump2d.InputError, "expected a number")
    assert e.key == "engine[1].linear_spring.kn", e.key
    e = expect_raise(lambda: sim.set_param(1, "nu", 0.3), clump2d.InputError, "unknown key")
    assert e.key == "engine[1].linear_spring.nu", e.key
    expect_raise(lambda: sim.set_param(9, "kn", 1e6), IndexError, "out of range")
    expect_raise(lambda: sim.set_param("hertz_mindlin", "kn", 1e6), KeyError, "no engine")
    # dt = 1e-5 s is fixed: kn = 1e12 puts it above the stability limit, which leapfrog's setup
    # refuses; the engines must be the ones before the call.
    e = expect_raise(lambda: sim.set_param(1, "kn", 1e12), clump2d.InputError, "setup refuses", "above")
    assert e.key == "engine[1].linear_spring.kn", e.key
    assert sim.engines()[1]["params"]["kn"] == 1e6
    sim.step(1000)
    plain = clump2d.Simulation(BOX)
    plain.step(2000)
    for k in ("x", "y", "vx", "omega"):
        assert np.array_equal(sim.grains[k], plain.grains[k]), "refused set_param changed the run: " + k
    return "IndexError/KeyError for walls and engines; InputError %s; run bit-identical after the refusals" % e.key


def row_control_vtk_targets(clump2d):
    import tempfile
    sim = clump2d.Simulation(REST)
    sim.step(10)
    top = pathlib.Path(tempfile.mkdtemp(dir=SCRATCH))
    fifo_dir = top / "fifo"
    fifo_dir.mkdir()
    os.mkfifo(fifo_dir / "vtk_grains.pvd")
    e = expect_raise(lambda: sim.write_vtk(str(fifo_dir)), clump2d.InputError, "is a named pipe", "nothing written")
    assert (fifo_dir / "vtk_grains.pvd").is_fifo() and not (fifo_dir / "vtk").exists()
    dangling = top / "dangling"
    (dangling / "vtk").mkdir(parents=True)
    os.symlink(top / "absent", dangling / "vtk" / ("elements_%012d.vtp" % 10))
    expect_raise(lambda: sim.write_vtk(str(dangling)), clump2d.InputError, "is a symbolic link")
    assert os.path.islink(dangling / "vtk" / ("elements_%012d.vtp" % 10)) and not (top / "absent").exists()
    link = top / "link"
    os.symlink(top / "elsewhere", link)
    expect_raise(lambda: sim.write_vtk(str(link)), clump2d.InputError, "not a directory")
    assert not (top / "elsewhere").exists()
    sim.write_vtk(str(top / "ok"))
    assert (top / "ok" / "vtk_grains.pvd").is_file()
    return "FIFO, dangling link and linked directory refused (%s)" % str(e)[:60]


ROWS = {name[4:]: fn for name, fn in sorted(globals().items()) if name.startswith("row_")}


def main():
    if len(sys.argv) > 3:  # one row, in this interpreter
        import clump2d  # MODULE_DIR on PYTHONPATH (tests/scripts.cmake), inherited by the rows
        detail = ROWS[sys.argv[3]](clump2d)
        print("row ok:", str(detail)[:300])
        return 0
    SCRATCH.mkdir(parents=True, exist_ok=True)
    failures = []
    for name in ROWS:
        p = subprocess.run([sys.executable, __file__, MODULE_DIR, str(SCRATCH), name], capture_output=True,
                           text=True, timeout=120, env=dict(os.environ, PYTHONFAULTHANDLER="1"))
        ok = p.returncode == 0
        lines = (p.stdout + p.stderr).strip().splitlines()
        why = lines[-1] if lines else ""
        if p.returncode < 0:
            why = "crashed the interpreter (signal %d): %s" % (-p.returncode, why)
        print("%-20s %s %s" % (name, "ok" if ok else "FAILED", why[:400]))
        if not ok:
            failures.append(name)
    print("python_hostile: %s" % ("FAILED: " + ", ".join(failures) if failures else "ok"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
