#!/usr/bin/python3.11
# Assembly-level cross-check against a native self-scatter ensemble: one native consolidation
# (assembly_prepare.toml), then the same shear (assembly_shear.toml) from that state natively as K
# replicas that differ only in round-off, once in YADE, and once natively with mu = 0.2 (negative
# control). Design and helpers: validation/ensemble_check.py.
#
#   /usr/bin/python3.11 -m validation.yade.compare_assembly --clump2d build/bin/clump2d [--out DIR]
#                       [--no-check] [--replicas 5] [--negative-mu 0.2 (0: none)] [--no-plot]
#
# Native replicas: [scene] dt moved by k = 0 .. 4 ulps (round-off only; each must report the dt it was
# given and they must not come out identical, ensemble_check.check_replicas). Judged by
# `clump2d compare --ensembles` with validation/tolerances/assembly_ensemble.toml on eps_a in
# [0, 10 %] (the bounds, each widened by band_sigma = 2 x the native sd):
#   |YADE - native mean| of sin(phi)_peak <= 0.02 + 2 sd(peak); RMS delta sin(phi) <= 0.03 + RMS of
#   2 sd over eps_a; |delta eps_v at 10 %| <= 0.005 + 2 sd(eps_v);
# plus, unwidened: lateral stress within 1 % of sigma0 in every run (max over rows after the first
# 0.5 % of axial strain, where the servo has taken hold) and 10 % reached.
# Negative control: the native mu = 0.2 run against the same native ensemble must FAIL some
# widened bound (exit 1 otherwise: the comparison could not tell a physical change).
# Writes DIR/comparison.json, DIR/compare (YADE vs ensemble: compare.md, sin_phi.png, eps_v.png),
# DIR/compare_negative and, if matplotlib is there, DIR/curves.png.
import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
CASES = os.path.join(HERE, "cases")
from validation import ensemble_check
from validation.clump2d_module import import_clump2d
from validation.yade.compare_particles import MODULE_DIR

clump2d = import_clump2d()


def read_series(path):
    return np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")


def shear_curve(d):
    m = (d["stage"] == "shear") & (d["step"] > 0)
    return {k: np.asarray(d[k][m], float) for k in ("step", "eps_a", "eps_v", "sin_phi", "sxx", "syy")}


def without_step0(src, dst):
    # YADE's row 0 has the forces of its dt = 0 set-up step, the native row 0 (a --from run) those
    # of its first step's contact pass: one shear increment apart. The comparison skips YADE's
    # step 0, as the ensemble tolerances were set (validation/README.md, Known remaining differences).
    os.makedirs(dst, exist_ok=True)
    with open(os.path.join(src, "series.csv")) as f:
        lines = f.readlines()
    cols = lines[0].strip().split(",")
    i_step, i_stage = cols.index("step"), cols.index("stage")
    keep = [lines[0]] + [ln for ln in lines[1:]
                         if not (ln.split(",")[i_stage] == "shear" and float(ln.split(",")[i_step]) == 0)]
    with open(os.path.join(dst, "series.csv"), "w") as f:
        f.writelines(keep)
    shutil.copy(os.path.join(src, "summary.json"), os.path.join(dst, "summary.json"))
    return dst


def default_clump2d():
    for cand in (os.environ.get("CLUMP2D_BIN", ""), os.path.join(REPO, "build", "bin", "clump2d")):
        if cand and os.access(cand, os.X_OK):
            return cand
    return shutil.which("clump2d") or "clump2d"


def lateral_errors(curves, sigma0):
    """Per run: the lateral stress's max and rms relative error past eps_a 0.5 %, the end strain, the peak."""
    lateral = {}
    for name, c in curves.items():
        m = c["eps_a"] >= 0.005
        lateral[name] = {"max_rel_error": float(np.max(np.abs(c["sxx"][m] / sigma0 - 1.0))),
                         "rms_rel_error": float(np.sqrt(np.mean((c["sxx"][m] / sigma0 - 1.0) ** 2))),
                         "eps_a_end": float(c["eps_a"][-1]), "sin_phi_peak": float(c["sin_phi"].max())}
    return lateral


def plot_curves(out, curves, replicas, negative, negative_mu, sigma0):
    """curves.png: sin phi, eps_v and the lateral stress against eps_a, replicas, YADE and the control."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 3, figsize=(13, 4))
        for name, c in curves.items():
            style = dict(color="C1", lw=1.6, label="YADE 2023.02a") if name == "yade" else dict(
                color="C0", lw=0.8, alpha=0.7, label="clump2d replicas" if name == os.path.basename(replicas[0]) else None)
            ax[0].plot(100 * c["eps_a"], c["sin_phi"], **style)
            ax[1].plot(100 * c["eps_a"], 100 * c["eps_v"], **style)
            ax[2].plot(100 * c["eps_a"], c["sxx"] / sigma0, **style)
        if negative:
            c = shear_curve(read_series(os.path.join(negative, "series.csv")))
            ax[0].plot(100 * c["eps_a"], c["sin_phi"], color="C3", lw=0.8, ls="--", label="native mu=%g" % negative_mu)
            ax[1].plot(100 * c["eps_a"], 100 * c["eps_v"], color="C3", lw=0.8, ls="--")
        for a, yl in zip(ax, ("sin phi = q/p", "eps_v (%)", "sigma_xx / sigma0")):
            a.set_xlabel("eps_a (%)")
            a.set_ylabel(yl)
            a.grid(alpha=0.3)
        ax[0].legend()
        fig.tight_layout()
        fig.savefig(os.path.join(out, "curves.png"), dpi=110)
    except ImportError:
        pass


def prepare(out, prep_scene, shear_scene):
    """The native consolidation, and the shear's dt checked against the consolidated contacts."""
    code, msg = clump2d.run_to_dir(prep_scene, os.path.join(out, "prepare"))
    if code != 0:
        raise SystemExit("native consolidation failed: " + msg)
    state = os.path.join(out, "prepare", "state_2_consolidate.state")
    # The shear's fixed dt must stay a safe step on the consolidated contacts: at most what the
    # preparation's critical_timestep (safety 0.5) gives when it re-estimates on them.
    sim = clump2d.Simulation(prep_scene, state, False)
    sim.setup()
    dt_safe = float(sim.state()["dt"])
    dt_shear = float(clump2d.read_scene(shear_scene)["dt"])
    if dt_shear > dt_safe:
        raise SystemExit("assembly_shear.toml dt %g s exceeds %g s, critical_timestep's value on the consolidated state"
                         % (dt_shear, dt_safe))
    return state, dt_safe, dt_shear


def run_yade(out, shear_scene, state):
    """The YADE shear from the consolidated state; its rows without step 0."""
    env = dict(os.environ, CLUMP2D_PYTHON=MODULE_DIR)
    cmd = ["yade", "-n", "-j1", "-x", os.path.join(HERE, "run_case.py"), shear_scene, "--state", state,
           "--out", os.path.join(out, "yade")]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=900)
    if r.returncode != 0 or not os.path.exists(os.path.join(out, "yade", "series.csv")):
        sys.stderr.write(r.stdout[-3000:] + r.stderr[-3000:])
        raise SystemExit("YADE shear failed")
    yade_rows = without_step0(os.path.join(out, "yade"), os.path.join(out, "yade_rows"))
    return yade_rows


def print_report(res, separation, crit, negative):
    print(json.dumps({k: v for k, v in res.items() if k != "yade_mapping"}, indent=1))
    print("compare_assembly: native replicas separate (|d sin_phi| > %g) from eps_a = %s, max |d sin_phi| %.4f" % (
        separation["separated_at_d_sin_phi"], "%.4f" % separation["separation_eps_a"]
        if separation["separation_eps_a"] is not None else "never", separation["max_abs_d_sin_phi"]))
    print("compare_assembly: " + ensemble_check.report_line(res["yade"]))
    if negative:
        print("compare_assembly: negative control " + ensemble_check.report_line(res["negative_control"]))
    print("compare_assembly: %s (%s)" % ("PASS" if res["pass"] else "FAIL",
                                         ", ".join("%s %s" % (k, "ok" if v else "FAILED") for k, v in crit.items())))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=os.path.join(os.getcwd(), "yade_assembly"))
    ap.add_argument("--clump2d", default=default_clump2d(), help="clump2d binary (for `clump2d compare`)")
    ap.add_argument("--no-check", action="store_true", help="always exit 0")
    ap.add_argument("--replicas", type=int, default=ensemble_check.REPLICAS,
                    help="native replicas (time step moved by 0 .. n-1 ulps)")
    ap.add_argument("--negative-mu", type=float, default=0.2, help="mu of the negative control (0: none)")
    ap.add_argument("--no-plot", action="store_true")
    args = ap.parse_args()
    out = args.out
    os.makedirs(out, exist_ok=True)
    prep_scene = os.path.join(CASES, "assembly_prepare.toml")
    shear_scene = os.path.join(CASES, "assembly_shear.toml")

    state, dt_safe, dt_shear = prepare(out, prep_scene, shear_scene)

    def native(name, overrides):
        # A shear from the common state with engine parameters set (validation/ensemble_check.py).
        scene = ensemble_check.write_variant(Path(shear_scene), Path(out) / "scenes" / (name + ".toml"), overrides)
        d = os.path.join(out, name)
        code, msg = clump2d.run_to_dir(str(scene), d, state)
        if code != 0:
            raise SystemExit("native shear %s failed: %s" % (name, msg))
        return d

    overrides = [ensemble_check.replica_overrides(Path(shear_scene), k) for k in range(args.replicas)]
    replicas = [native("native_ulp%d" % k, ov) for k, ov in enumerate(overrides)]
    separation = ensemble_check.check_replicas([Path(d) for d in replicas], overrides)
    negative = None
    if args.negative_mu > 0:
        negative = native("negative_mu%g" % args.negative_mu, {"yade_cundall_strack": {"mu": args.negative_mu}})

    yade_rows = run_yade(out, shear_scene, state)

    code_y, cj_y = ensemble_check.compare(args.clump2d, Path(out) / "compare", [Path(d) for d in replicas],
                                          ("yade", Path(yade_rows)), "/usr/bin/python3.11", plot=not args.no_plot)
    res = {"replicas": args.replicas, "native_separation": separation, "dt_s": dt_shear, "dt_safe_s": dt_safe,
           "yade": ensemble_check.summary(cj_y, "yade")}
    if negative:
        code_n, cj_n = ensemble_check.compare(args.clump2d, Path(out) / "compare_negative",
                                              [Path(d) for d in replicas], ("negative", Path(negative)),
                                              "/usr/bin/python3.11", plot=False)
        res["negative_control"] = dict(ensemble_check.summary(cj_n, "native mu=%g" % args.negative_mu),
                                       mu=args.negative_mu)

    sigma0 = json.load(open(os.path.join(replicas[0], "summary.json")))["sigma0_Pa"]
    res["sigma0_Pa"] = sigma0
    curves = {os.path.basename(d): shear_curve(read_series(os.path.join(d, "series.csv"))) for d in replicas}
    curves["yade"] = shear_curve(read_series(os.path.join(out, "yade", "series.csv")))
    lateral = lateral_errors(curves, sigma0)
    res["runs"] = lateral
    ysum = json.load(open(os.path.join(out, "yade", "summary.json")))
    res["yade_mapping"] = ysum.get("yade_mapping", {})
    res["wall_time_s"] = {"native": [json.load(open(os.path.join(d, "timing.json")))["wall_time_s"] for d in replicas],
                          "yade": ysum["wall_time_s"]}
    crit = {
        # The same scene and state must give YADE the native dt, bit for bit (run_case.py reads it
        # as `clump2d run --from` does).
        "yade_same_dt": ysum["dt_s"] == json.load(open(os.path.join(replicas[0], "summary.json")))["dt_s"],
        "yade_within_widened_bounds": code_y == 0 and res["yade"]["verdict"] == "pass",
        "end_strain_reached": min(v["eps_a_end"] for v in lateral.values()) >= 0.099,
        "lateral_stress_native": max(v["max_rel_error"] for k, v in lateral.items() if k != "yade") <= 0.01,
        "lateral_stress_yade": lateral["yade"]["max_rel_error"] <= 0.01,
    }
    if negative:
        crit["negative_control_fails"] = code_n == 1 and res["negative_control"]["verdict"] == "fail"
    crit = {k: bool(v) for k, v in crit.items()}
    res["criteria"] = crit
    res["pass"] = all(crit.values())
    with open(os.path.join(out, "comparison.json"), "w") as f:
        json.dump(res, f, indent=2)
    if not args.no_plot:
        plot_curves(out, curves, replicas, negative, args.negative_mu, sigma0)
    print_report(res, separation, crit, negative)
    sys.exit(0 if (res["pass"] or args.no_check) else 1)


if __name__ == "__main__":
    main()
