#!/usr/bin/python3.11
# Particle-level cross-check: runs each scene natively (clump2d module) and in YADE (run_case.py),
# and compares the grain trajectories row by row (same dt, same output steps).
#
#   /usr/bin/python3.11 -m validation.yade.compare_particles [--tol 1e-4] [--out DIR] SCENE.toml ...
#   (from the repository root, or with it on PYTHONPATH)
#
# Relative error of a quantity = max over rows and grains of |native - yade| divided by its scale:
#   x, y   the largest displacement of any grain from its start (m): the error is measured against
#          how far the grains moved, not against the coordinates' magnitude (far stricter);
#   theta  the largest rotation from the start (rad), floor 1e-3 rad;
#   vx, vy the largest speed, omega the largest |spin| (floor: speed / smallest radius).
# Exit status 1 when any error exceeds --tol.
import json
import os
import subprocess
import sys

import numpy as np

from validation import clump2d_module

MODULE_DIR = clump2d_module.module_dir()
if MODULE_DIR is None:
    raise SystemExit("compare_particles.py: clump2d module not found (build target clump2d_py or set CLUMP2D_PYTHON)")

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))


def run_yade(scene, out, interval):
    env = dict(os.environ, CLUMP2D_PYTHON=MODULE_DIR)
    cmd = ["yade", "-n", "-j1", "-x", os.path.join(HERE, "run_case.py"), scene, "--out", out,
           "--interval", str(interval), "--trajectory"]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    if r.returncode != 0 or not os.path.exists(os.path.join(out, "trajectory.csv")):
        sys.stderr.write(r.stdout[-3000:] + r.stderr[-3000:])
        raise SystemExit("compare_particles.py: YADE run failed for %s" % scene)
    d = np.genfromtxt(os.path.join(out, "trajectory.csv"), delimiter=",", names=True)
    steps = np.unique(d["step"]).astype(int)
    ng = int(d["grain"].max()) + 1
    tr = {k: d[k].reshape(len(steps), ng) for k in ("x", "y", "theta", "vx", "vy", "omega")}
    return steps, tr


def compare(scene, out_root, tol, interval):
    clump2d = clump2d_module.import_clump2d()
    name = os.path.splitext(os.path.basename(scene))[0]
    out = os.path.join(out_root, name)
    os.makedirs(out, exist_ok=True)
    nat = clump2d.run(scene, interval=interval, trajectory=True)
    nsteps = nat["step"].astype(int)
    nt = nat["trajectory"]
    ysteps, yt = run_yade(scene, os.path.join(out, "yade"), interval)
    if len(nsteps) != len(ysteps) or np.any(nsteps != ysteps):
        raise SystemExit("compare_particles.py: %s: native rows %s and YADE rows %s differ"
                         % (name, nsteps[:5], ysteps[:5]))
    sc = clump2d.read_scene(scene)
    rmin = float(np.min(sc["elements"]["r"]))
    disp = max(np.max(np.abs(nt["x"] - nt["x"][0])), np.max(np.abs(nt["y"] - nt["y"][0])))
    speed = max(np.max(np.abs(nt["vx"])), np.max(np.abs(nt["vy"])))
    scales = {
        "x": disp, "y": disp,
        "theta": max(np.max(np.abs(nt["theta"] - nt["theta"][0])), 1e-3),
        "vx": speed, "vy": speed,
        "omega": max(np.max(np.abs(nt["omega"])), speed / rmin),
    }
    res = {}
    for k, s in scales.items():
        e = np.abs(nt[k] - yt[k])
        res[k] = float(np.max(e) / s)
    worst = max(res.values())
    report = {"scene": name, "rows": int(len(nsteps)), "scales": scales, "relative_error": res,
              "max_relative_error": worst, "tolerance": tol, "pass": worst <= tol}
    with open(os.path.join(out, "comparison.json"), "w") as f:
        json.dump(report, f, indent=2)
    np.savez(os.path.join(out, "native_trajectory.npz"), step=nsteps, **nt)
    print("%-16s rows %4d  " % (name, len(nsteps)) +
          "  ".join("%s %.2e" % (k, v) for k, v in res.items()) + "  -> %s" % ("ok" if worst <= tol else "FAIL"))
    return worst <= tol


def main():
    args = sys.argv[1:]
    tol, out, interval = 1e-4, os.path.join(os.getcwd(), "yade_particles"), 5
    scenes = []
    i = 0
    while i < len(args):
        if args[i] == "--tol":
            tol = float(args[i + 1]); i += 2
        elif args[i] == "--out":
            out = args[i + 1]; i += 2
        elif args[i] == "--interval":
            interval = int(args[i + 1]); i += 2
        else:
            scenes.append(os.path.abspath(args[i])); i += 1
    if not scenes:
        raise SystemExit(__doc__ or "usage: compare_particles.py [--tol T] [--out DIR] SCENE.toml ...")
    ok = all([compare(s, out, tol, interval) for s in scenes])
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
