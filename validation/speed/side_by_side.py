#!/usr/bin/python3.11
"""Native vs YADE (-j1) vs LIGGGHTS (2-D fix rigid) time per step on the same dense scene, as ratios.

    /usr/bin/python3.11 validation/speed/side_by_side.py [--clump2d build/bin/clump2d] [--series high]
        [--grains 1000] [--decomposition greedy|corners] [--steps 2000] [--cache bench_cache] [--work side_by_side] [--out FILE.json]

The scene is the shear stage of a biaxial test on the state `clump2d bench speed` prepares and caches
(--grains grains of --series, consolidated at 1 MPa through biaxial_protocol, paper damping). The
same state is stepped for --steps steps at the same fixed dt (the native critical_timestep x 0.5 of
the prepared state) by the three engines, through the repository's drivers:
  native    `clump2d run SCENE --from STATE --threads 1`; timing.json wall_time_s is the
            stepping loop only (after setup). The shear is cut at --steps, so clump2d exits 4
            ("stage shear was still running"): a timing, not a result; the harness accepts that
            one reason only (TIMING_ONLY_REASON) and stops on any other;
  YADE      `yade -n -j1 -x validation/yade/run_case.py SCENE --state STATE` (the driver's clump
            mapping); its wall_time_s covers O.run only (the scene is built before);
  LIGGGHTS  `validation/liggghts/run_case.py SCENE --from STATE --approximate` (setup a: true 2-D
            fix rigid; `clump2d export` converts the scene); timed from the "Loop time of" lines of
            log.liggghts (stepping only, summed over the servo's run segments).
Pipeline: verlet_collider, linear_spring (kn = ks = 2.45e9 N/m, mu = 0.5), biaxial_protocol (shear,
lateral servo at 1 MPa), local_damping 0.3, leapfrog. YADE maps it term by term (Cundall-Strack law,
NewtonIntegrator damping); LIGGGHTS runs hooke/stiffness with tangential history and no local damping
(`--approximate`: it has none), and servoes the lateral stress from the script every 40 steps.
Each engine runs --steps and --steps/4 steps: CPU per step = difference of the process CPU times /
difference of the steps (setup removed, robust on a shared machine); the stepping wall time of the
long run is printed too. Figures are printed, not asserted. YADE's and LIGGGHTS' times include their
output (the drivers' recorders every --steps/10 steps; LIGGGHTS' servo thermo every 40 steps).
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent


def shear_scene(dt: float, steps: int, interval: int) -> str:
    # One placeholder grain: --from / --state replaces grains, elements, cell and contacts.
    return f"""[scene]
name = "side-by-side"
seed = 1
density = 2000.0
thickness = 0.1          # m: YADE slab z-size (> largest element diameter, 40 mm)
dt = {dt!r}
steps = {steps}
output_interval = {interval}
snapshots = false

[cell]
periodic = true
size = [1.0, 1.0]

[[grain]]
elements = [[0.5, 0.5, 0.01]]

[[engine]]
type = "verlet_collider"

[[engine]]
type = "linear_spring"
kn = 2.45e9
ks = 2.45e9
mu = 0.5

[[engine]]
type = "biaxial_protocol"
boundary = "periodic"
start_stage = "shear"
sigma0 = 1e6
shear_rate = 0.5
shear_strain = 2.0

[[engine]]
type = "local_damping"
lambda = 0.3
velocity = "predicted"

[[engine]]
type = "leapfrog"
"""


def find_clump2d(explicit: str | None) -> str:
    for c in [explicit, os.environ.get("CLUMP2D_BIN")] + [str(REPO / d / "bin" / "clump2d") for d in ("build", "build-release")]:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    raise SystemExit("side_by_side: clump2d binary not found (--clump2d)")


def module_dir(clump2d: str) -> str:
    d = Path(clump2d).resolve().parent.parent / "python"
    return str(d)


def children_cpu() -> float:
    import resource
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


# A timed run shears for --steps steps, not to the end of the protocol: clump2d marks such a run
# invalid (exit 4, "the protocol did not finish: stage shear ... was still running when the run
# ended"), which is right for a result and expected for a timing. The harness accepts exactly that
# one reason and nothing else: any other invalid reason (a lost servo, a blow-up) stops it.
TIMING_ONLY_REASON = re.compile(r"^the protocol did not finish: stage shear \(from step -?\d+\) was still running "
                                r"when the run ended$")


def timing_only(out: Path) -> bool:
    """Whether `out` is a timed partial shear: exit 4 whose only invalid reason is the unfinished shear."""
    try:
        s = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        return False
    reasons = s.get("invalid_reasons") or []
    return s.get("valid") is False and bool(reasons) and all(TIMING_ONLY_REASON.match(r) for r in reasons)


def run(cmd, env=None, log=None, accept=None):
    t0, c0 = time.time(), children_cpu()
    r = subprocess.run([str(c) for c in cmd], env=env, capture_output=True, text=True)
    if log:
        Path(log).write_text(r.stdout + r.stderr)
    if r.returncode != 0 and not (accept and accept(r.returncode)):
        sys.stderr.write((r.stdout + r.stderr)[-4000:])
        raise SystemExit("side_by_side: failed: " + " ".join(map(str, cmd)))
    return time.time() - t0, children_cpu() - c0


def prepared_state(a, clump2d) -> Path:
    """The prepared dense state (cached by `clump2d bench speed`; prepared here if absent)."""
    # The prepared dense state (cached by `clump2d bench speed`; prepared here if absent).
    decomp = "_rmin0.03_mc0" if a.decomposition == "greedy" else "_rmin0.015_mc0_dcorners"
    pattern = os.path.join(a.cache, f"{a.series}_n{a.grains}_seed1_f0.02{decomp}_s*_paper_*", "consolidated.state")
    found = sorted(glob.glob(pattern))
    if not found:
        print("side_by_side: preparing the state with clump2d bench speed (minutes)", flush=True)
        run([clump2d, "bench", "speed", "--series", a.series, "--grains", str(a.grains), "--tiles", "1", "--steps", "10",
             "--warmup", "0", "--cache", a.cache, "--decomposition", a.decomposition])
        found = sorted(glob.glob(pattern))
    state = Path(found[0]).resolve()
    return state


def print_table(res, prep):
    """Per engine: wall and CPU time per step and per element-step, and the ratios to native (into res)."""
    el = prep["elements"]
    base = res["engines"]["native"]["stepping_s"] / res["engines"]["native"]["steps"]
    base_cpu = res["engines"]["native"]["cpu_per_step_s"]
    print(f"\n{'engine':9s} {'steps':>6s} {'ms/step wall':>13s} {'ns/el-step wall':>16s} {'vs native':>10s}"
          f" {'ms/step CPU':>12s} {'ns/el-step CPU':>15s} {'vs native':>10s}")
    for name, e in res["engines"].items():
        per = e["stepping_s"] / max(1, e["steps"])
        e["ns_per_step_wall"] = 1e9 * per
        e["ns_per_element_step_wall"] = 1e9 * per / el
        e["ratio_to_native_wall"] = per / base
        e["ns_per_element_step_cpu"] = 1e9 * e["cpu_per_step_s"] / el
        e["ratio_to_native_cpu"] = e["cpu_per_step_s"] / base_cpu
        print(f"{name:9s} {e['steps']:6d} {1e3 * per:13.3f} {e['ns_per_element_step_wall']:16.1f} "
              f"{e['ratio_to_native_wall']:9.2f}x {1e3 * e['cpu_per_step_s']:12.3f} {e['ns_per_element_step_cpu']:15.1f} "
              f"{e['ratio_to_native_cpu']:9.2f}x")


# Each engine runs twice, for --steps and --steps/4 steps: the difference of the process CPU
# times over the difference of the steps is CPU per step with every setup cost removed (robust
# on a shared machine, where wall time is not); the stepping wall time of the long run is the
# drivers' own (native and YADE: their loop only; LIGGGHTS: the "Loop time of" lines). ctx is
# (clump2d binary, work directory, prepared state, dt).
def native(ctx, steps, tag):
    clump2d, work, state, dt = ctx
    out = work / ("native" + tag)
    scene_n = work / ("scene%s.toml" % tag)
    scene_n.write_text(shear_scene(dt, steps, max(1, steps // 10)))
    wall, cpu = run([clump2d, "run", scene_n, "--from", state, "--out", out, "--quiet", "--threads", "1"],
                    accept=lambda rc: rc == 4 and timing_only(out))
    t = json.loads((out / "timing.json").read_text())
    # summary.json's steps is the state's step counter (the preparation's steps included):
    # the steps this run took are timing.json's.
    return t["wall_time_s"], t["steps_this_process"], wall, cpu


def yade(ctx, steps, tag):
    clump2d, work, state, dt = ctx
    out = work / ("yade" + tag)
    scene_n = work / ("scene%s.toml" % tag)
    scene_n.write_text(shear_scene(dt, steps, max(1, steps // 10)))
    env = dict(os.environ, CLUMP2D_PYTHON=module_dir(clump2d))
    wall, cpu = run(["yade", "-n", "-j1", "-x", REPO / "validation" / "yade" / "run_case.py", scene_n, "--state", state,
                     "--out", out, "--interval", str(max(1, steps // 10))], env=env, log=work / ("yade%s.log" % tag))
    s = json.loads((out / "summary.json").read_text())
    return s["wall_time_s"], s["steps"], wall, cpu


def liggghts(ctx, steps, tag):
    clump2d, work, state, dt = ctx
    out = work / ("liggghts" + tag)
    scene_n = work / ("scene%s.toml" % tag)
    scene_n.write_text(shear_scene(dt, steps, max(1, steps // 10)))
    wall, cpu = run([REPO / "validation" / "liggghts" / "run_case", scene_n, "--from", state,
                     "--out", out, "--clump2d", clump2d, "--steps", str(steps), "--approximate"],
                    log=work / ("liggghts%s.log" % tag))
    loop_s, loop_steps = 0.0, 0
    for m in re.finditer(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps",
                         (out / "liggghts" / "log.liggghts").read_text()):
        loop_s += float(m.group(1))
        loop_steps += int(m.group(2))
    return loop_s, loop_steps, wall, cpu


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--clump2d")
    ap.add_argument("--series", default="high")
    ap.add_argument("--grains", type=int, default=1000)
    ap.add_argument("--decomposition", default="greedy", choices=["greedy", "corners"],
                    help="clumps of the prepared state: greedy 0.02 (min radius 0.03) or the campaign's corners "
                         "(min radius 0.015)")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--cache", default="bench_cache")
    ap.add_argument("--work", default="side_by_side")
    ap.add_argument("--out", help="write the figures as JSON")
    ap.add_argument("--skip", default="", help="comma list of engines to skip: yade, liggghts")
    ap.add_argument("--expect", default="", help="comma list of engines that must be timed (the ctest smoke run: an "
                                                 "engine that is not installed is then a failure, not a skip)")
    a = ap.parse_args()
    clump2d = find_clump2d(a.clump2d)
    work = Path(a.work).resolve()
    work.mkdir(parents=True, exist_ok=True)
    skip = set(x for x in a.skip.split(",") if x)

    state = prepared_state(a, clump2d)
    prep = json.loads((state.parent / "prepared.json").read_text())
    dt = float(prep["dt_s"])
    print(f"side_by_side: state {state} ({prep['grains']} grains, {prep['elements']} elements), dt {dt:.4g} s, "
          f"{a.steps} steps", flush=True)

    res = {"grains": prep["grains"], "elements": prep["elements"], "dt_s": dt, "steps": a.steps, "state": str(state),
           "decomposition": a.decomposition,
           "date": time.strftime("%Y-%m-%d %H:%M"), "engines": {}}
    try:
        res["commit"] = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True,
                                       text=True).stdout.strip()
    except OSError:
        pass

    engines = [("native", native)]
    if "yade" not in skip and shutil.which("yade"):
        engines.append(("yade", yade))
    if "liggghts" not in skip and shutil.which("liggghts"):
        engines.append(("liggghts", liggghts))
    for name, fn in engines:
        print(f"side_by_side: {name} ...", flush=True)
        st, n, wall, cpu = fn((clump2d, work, state, dt), a.steps, "")
        st_s, n_s, wall_s, cpu_s = fn((clump2d, work, state, dt), max(1, a.steps // 4), "_short")
        res["engines"][name] = {"stepping_s": st, "steps": n, "process_wall_s": wall, "process_cpu_s": cpu,
                                "short_steps": n_s, "short_process_cpu_s": cpu_s,
                                "cpu_per_step_s": (cpu - cpu_s) / max(1, n - n_s)}

    print_table(res, prep)
    if a.out:
        Path(a.out).write_text(json.dumps(res, indent=2) + "\n")
        print("side_by_side: wrote", a.out)
    missing = [e for e in a.expect.split(",") if e and e not in res["engines"]]
    # The stepping time and step count each engine reports (its own loop timer) must be there; the
    # CPU difference of a long and a short run is not checked: at a smoke run's few hundred steps
    # it is within the startup's scatter (YADE's ~1 s) and can come out negative.
    bad = [n for n, e in res["engines"].items() if not (e["stepping_s"] > 0 and e["steps"] == a.steps)]
    if missing or bad:
        print(f"side_by_side: not timed: {', '.join(missing) or '-'}; no valid per-step time: {', '.join(bad) or '-'}",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
