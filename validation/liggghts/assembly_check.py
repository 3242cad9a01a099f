#!/usr/bin/python3.11
"""Assembly-level cross-check, setup (a) (ctest -L liggghts), against a native self-scatter ensemble.

Prepares ~150 clumped grains natively (assembly_prep.toml: compaction, consolidation to sigma0 with
mu = 0 so that no tangential spring is loaded), then shears that state to eps_a = 10 %
(assembly_shear.toml) natively as 5 replicas that differ only in round-off (dt = 1.5e-6 s moved by
k = 0 .. 4 ulps), once in LIGGGHTS 2-D fix rigid, and once natively with mu = 0.3 (negative
control). Design and helpers: validation/ensemble_check.py.

Verdict by `clump2d compare --ensembles` with validation/tolerances/assembly_ensemble.toml on
eps_a in [0, W], W = 10 % or, if LIGGGHTS' servo loses the lateral stress before that (mean error
over 0.5 % of strain above 10 %), the strain where it does (W must pass the native peak by 1 %):
LIGGGHTS against the native mean, |d sin(phi)_peak| <= 0.02, RMS d sin(phi) <= 0.03, |d eps_v at
10 %| <= 0.005 (the issue's bounds), each widened by 2 x the native sd; 10 % reached by every run.
The replicas must each report the dt they were given and must not be identical
(ensemble_check.check_replicas). The negative control must FAIL the same comparison. Writes
WORK/comparison.json, WORK/compare (compare.md, sin_phi.png, eps_v.png), WORK/compare_negative.

--jobs 2 runs LIGGGHTS and the native replicas two at a time (the ctest reserves 2 processors).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
from validation import ensemble_check
from validation.liggghts import compare_series


def servo_window(lig, replicas) -> float:
    """The end of the compared strain window (see main): where the LIGGGHTS servo lost sigma3."""
    lig_ea, _, _, lig_sxx = compare_series.shear_rows(lig)
    sigma0 = float(np.median(compare_series.shear_rows(replicas[0])[3]))
    lig_err = np.abs(lig_sxx / sigma0 - 1.0)
    window = 0.1
    for i in range(len(lig_ea)):
        recent = (lig_ea > lig_ea[i] - 0.005) & (lig_ea <= lig_ea[i])
        if lig_ea[i] > 0.005 and float(lig_err[recent].mean()) > 0.10:
            window = float(min(0.1, lig_ea[i] - 0.005))
            break
    return window


def print_report(r, separation, window, native_peak_strain, crit, negative):
    print("assembly_check: native replicas separate (|d sin_phi| > %g) from eps_a = %s; LIGGGHTS servo error "
          "mean %.4f, max %.3f (%d-step means); window [0, %.4f], native peak at %.4f" % (
              separation["separated_at_d_sin_phi"], "%.4f" % separation["separation_eps_a"]
              if separation["separation_eps_a"] is not None else "never", r["liggghts_servo"]["servo_mean_error"],
              r["liggghts_servo"]["servo_max_error"], r["liggghts_servo"]["servo_interval_steps"], window,
              native_peak_strain))
    print("assembly_check: " + ensemble_check.report_line(r["liggghts"]))
    if negative:
        print("assembly_check: negative control " + ensemble_check.report_line(r["negative_control"]))
    print("assembly_check: %s (%s)" % ("PASS" if r["pass"] else "FAIL",
                                       ", ".join("%s %s" % (k, "ok" if v else "FAILED") for k, v in crit.items())))


def shears(args, shear_scene: Path, state: Path, overrides: list, run, done):
    """The shears from the common state, --jobs at a time: LIGGGHTS, the native replicas and the
    negative control (None without); their directories."""
    w = args.work

    def native(name: str, overrides: dict) -> Path:
        # A shear from the common state with engine parameters set (validation/ensemble_check.py).
        scene = ensemble_check.write_variant(shear_scene, w / "scenes" / (name + ".toml"), overrides)
        if not done(w / name):
            run([args.clump2d, "run", scene, "--from", state, "--out", w / name, "--quiet"])
        return w / name

    def liggghts() -> Path:
        if not done(w / "liggghts"):
            run([HERE / "run_case", shear_scene, "--from", state, "--out", w / "liggghts",
                 "--clump2d", args.clump2d])
        return w / "liggghts"

    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        lig_f = pool.submit(liggghts)  # first: the longest run
        rep_f = [pool.submit(native, "native_ulp%d" % k, ov) for k, ov in enumerate(overrides)]
        neg_f = (pool.submit(native, "negative_mu%g" % args.negative_mu,
                             {"liggghts_hooke_stiffness": {"mu": args.negative_mu}})
                 if args.negative_mu > 0 else None)
        lig = lig_f.result()
        replicas = [f.result() for f in rep_f]
        negative = neg_f.result() if neg_f else None
    return lig, replicas, negative


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--clump2d", required=True)
    ap.add_argument("--work", type=Path, required=True)
    ap.add_argument("--replicas", type=int, default=ensemble_check.REPLICAS,
                    help="native replicas (time step moved by 0 .. n-1 ulps)")
    ap.add_argument("--negative-mu", type=float, default=0.3, help="mu of the negative control (0: none)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (LIGGGHTS and native replicas)")
    ap.add_argument("--no-plot", action="store_true")
    ap.add_argument("--reuse", action="store_true",
                    help="keep the runs already in WORK (summary.json present) and only judge again")
    args = ap.parse_args()
    w = args.work
    cases = HERE / "cases"
    shear_scene = cases / "assembly_shear.toml"
    run = lambda cmd: subprocess.run([str(c) for c in cmd], check=True)
    done = lambda d: args.reuse and (d / "summary.json").exists()
    if not done(w / "prep"):
        run([args.clump2d, "run", cases / "assembly_prep.toml", "--out", w / "prep", "--quiet"])
    state = w / "prep" / "state_2_consolidate.state"

    overrides = [ensemble_check.replica_overrides(shear_scene, k) for k in range(args.replicas)]
    lig, replicas, negative = shears(args, shear_scene, state, overrides, run, done)
    dirs = replicas + ([negative] if negative else [])
    separation = ensemble_check.check_replicas(replicas, overrides)

    # Compare where both engines run the same test: sigma3 held at sigma0. The LIGGGHTS servo
    # (fix deform re-issued every 40 steps) fluctuates by ~0.5 % on the Love stress; reading the
    # old virial measure it lost the lateral stress in post-peak stress drops (seen: sxx 1.06 ->
    # 1.50 sigma0 from eps_a = 5.8 %; a limit cycle of -0.3 .. 2.5 sigma0 from 4.1 % on the state
    # of c1806a7), and past such a point sin(phi) is no longer the same quantity. The window ends where the mean
    # |sxx/sigma0 - 1| over the last 0.5 % of axial strain first exceeds 10 % (at 10 % strain if
    # never), and it must extend past the native peak by 1 % of strain, or the check fails (it
    # cannot become vacuous).
    window = servo_window(lig, replicas)
    native_peak_strain = max(float(ea[np.argmax(sp)]) for ea, sp, _, _ in (compare_series.shear_rows(d) for d in replicas))
    code_l, cj_l = ensemble_check.compare(args.clump2d, w / "compare", replicas, ("liggghts", lig),
                                          "/usr/bin/python3.11", max_strain=window, plot=not args.no_plot)
    r = {"replicas": args.replicas, "native_separation": separation,
         "liggghts": ensemble_check.summary(cj_l, "liggghts"), "window_eps_a": window,
         "native_peak_eps_a": native_peak_strain}
    if negative:
        code_n, cj_n = ensemble_check.compare(args.clump2d, w / "compare_negative", replicas,
                                              ("negative", negative), "/usr/bin/python3.11", max_strain=window,
                                              plot=False)
        r["negative_control"] = dict(ensemble_check.summary(cj_n, "native mu=%g" % args.negative_mu),
                                     mu=args.negative_mu)
    # The single-run comparisons of before (LIGGGHTS against each replica), for information.
    r["single_run"] = {d.name: {k: v for k, v in compare_series.compare(d, lig, 0.1).items()
                                if k in ("d_sin_phi_peak", "rms_d_sin_phi", "d_eps_v_end")} for d in replicas}
    summ = json.loads((lig / "summary.json").read_text())
    r["liggghts_servo"] = {k: summ.get(k) for k in ("servo_interval_steps", "servo_gain_per_interval",
                                                     "servo_max_error", "servo_mean_error")}
    r["wall_time_s"] = {"liggghts": summ.get("wall_time_s"),
                        "native": [json.loads((d / "timing.json").read_text()).get("wall_time_s")
                                   if (d / "timing.json").exists() else None for d in dirs]}
    ends = [compare_series.shear_rows(d)[0][-1] for d in replicas + [lig]]
    crit = {"liggghts_within_widened_bounds": code_l == 0 and r["liggghts"]["verdict"] == "pass",
            "end_strain_reached": bool(min(ends) >= 0.099),
            "window_past_native_peak": bool(window >= native_peak_strain + 0.01)}
    if negative:
        crit["negative_control_fails"] = code_n == 1 and r["negative_control"]["verdict"] == "fail"
    r["criteria"] = crit
    r["pass"] = all(crit.values())
    (w / "comparison.json").write_text(json.dumps(r, indent=2) + "\n")
    print(json.dumps(r, indent=2))
    print_report(r, separation, window, native_peak_strain, crit, negative)
    return 0 if r["pass"] else 1


if __name__ == "__main__":
    sys.exit(main())
