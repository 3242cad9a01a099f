#!/usr/bin/python3.11
# Assembly-level cross-check: one native consolidation (assembly_prepare.toml), then the same shear
# (assembly_shear.toml) from that state in both engines, compared on the curves.
#
#   /usr/bin/python3.11 validation/yade/compare_assembly.py [--out DIR] [--no-check]
#
# Criteria (from the YADE cross-check issue), on the shear stage, curves taken against eps_a:
#   |delta sin(phi)_peak| <= 0.02; RMS delta sin(phi) <= 0.03 (YADE interpolated onto the native rows,
#   eps_a in (0, 10 %]); |delta eps_v at 10 %| <= 0.005; lateral stress within 1 % of sigma0 in both
#   engines (max over rows after the first 0.5 % of axial strain, where the servo has taken hold).
# Writes DIR/comparison.json and, if matplotlib is there, DIR/curves.png (the curves side by side).
import json
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
CASES = os.path.join(HERE, "cases")
sys.path.insert(0, HERE)
from compare_particles import MODULE_DIR  # noqa: E402  (also puts the module on sys.path)
import clump2d  # noqa: E402


def read_series(path):
    d = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    return d


def shear_curve(d):
    m = (d["stage"] == "shear") & (d["step"] > 0)
    return {k: np.asarray(d[k][m], float) for k in ("step", "eps_a", "eps_v", "sin_phi", "sxx", "syy")}


def main():
    args = sys.argv[1:]
    out = os.path.join(os.getcwd(), "yade_assembly")
    check = True
    if "--out" in args:
        out = args[args.index("--out") + 1]
    if "--no-check" in args:
        check = False
    os.makedirs(out, exist_ok=True)
    prep_scene = os.path.join(CASES, "assembly_prepare.toml")
    shear_scene = os.path.join(CASES, "assembly_shear.toml")

    code, msg = clump2d.run_to_dir(prep_scene, os.path.join(out, "prepare"))
    if code != 0:
        raise SystemExit("native consolidation failed: " + msg)
    state = os.path.join(out, "prepare", "state_2_consolidate.state")
    code, msg = clump2d.run_to_dir(shear_scene, os.path.join(out, "native"), state)
    if code != 0:
        raise SystemExit("native shear failed: " + msg)
    env = dict(os.environ, CLUMP2D_PYTHON=MODULE_DIR)
    cmd = ["yade", "-n", "-j1", "-x", os.path.join(HERE, "run_case.py"), shear_scene, "--state", state,
           "--out", os.path.join(out, "yade")]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=900)
    if r.returncode != 0 or not os.path.exists(os.path.join(out, "yade", "series.csv")):
        sys.stderr.write(r.stdout[-3000:] + r.stderr[-3000:])
        raise SystemExit("YADE shear failed")

    sigma0 = json.load(open(os.path.join(out, "native", "summary.json")))["sigma0_Pa"]
    n = shear_curve(read_series(os.path.join(out, "native", "series.csv")))
    y = shear_curve(read_series(os.path.join(out, "yade", "series.csv")))
    end = min(n["eps_a"][-1], y["eps_a"][-1])
    sel = n["eps_a"] <= end
    y_sin = np.interp(n["eps_a"][sel], y["eps_a"], y["sin_phi"])
    d_sin = n["sin_phi"][sel] - y_sin
    res = {
        "sigma0_Pa": sigma0,
        "rows_native": int(len(n["step"])), "rows_yade": int(len(y["step"])),
        "eps_a_end_native": float(n["eps_a"][-1]), "eps_a_end_yade": float(y["eps_a"][-1]),
        "sin_phi_peak_native": float(n["sin_phi"].max()), "sin_phi_peak_yade": float(y["sin_phi"].max()),
        "eps_a_at_peak_native": float(n["eps_a"][np.argmax(n["sin_phi"])]),
        "eps_a_at_peak_yade": float(y["eps_a"][np.argmax(y["sin_phi"])]),
        "rms_delta_sin_phi": float(np.sqrt(np.mean(d_sin ** 2))),
        "max_abs_delta_sin_phi": float(np.max(np.abs(d_sin))),
        "eps_v_end_native": float(np.interp(end, n["eps_a"], n["eps_v"])),
        "eps_v_end_yade": float(np.interp(end, y["eps_a"], y["eps_v"])),
    }
    res["delta_sin_phi_peak"] = res["sin_phi_peak_native"] - res["sin_phi_peak_yade"]
    res["delta_eps_v_end"] = res["eps_v_end_native"] - res["eps_v_end_yade"]
    for name, c in (("native", n), ("yade", y)):
        m = c["eps_a"] >= 0.005
        res["lateral_stress_max_rel_error_" + name] = float(np.max(np.abs(c["sxx"][m] / sigma0 - 1.0)))
        res["lateral_stress_rms_rel_error_" + name] = float(np.sqrt(np.mean((c["sxx"][m] / sigma0 - 1.0) ** 2)))
    ysum = json.load(open(os.path.join(out, "yade", "summary.json")))
    res["yade_mapping"] = ysum.get("yade_mapping", {})
    res["wall_time_s"] = {"native": json.load(open(os.path.join(out, "native", "summary.json")))["wall_time_s"],
                          "yade": ysum["wall_time_s"]}
    crit = {
        "delta_sin_phi_peak": abs(res["delta_sin_phi_peak"]) <= 0.02,
        "rms_delta_sin_phi": res["rms_delta_sin_phi"] <= 0.03,
        "delta_eps_v_end": abs(res["delta_eps_v_end"]) <= 0.005,
        "end_strain_reached": end >= 0.099,
        "lateral_stress_native": res["lateral_stress_max_rel_error_native"] <= 0.01,
        "lateral_stress_yade": res["lateral_stress_max_rel_error_yade"] <= 0.01,
    }
    crit = {k: bool(v) for k, v in crit.items()}
    res["criteria"] = crit
    res["pass"] = all(crit.values())
    with open(os.path.join(out, "comparison.json"), "w") as f:
        json.dump(res, f, indent=2)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 3, figsize=(13, 4))
        for c, lab in ((n, "clump2d (yade_cundall_strack)"), (y, "YADE 2023.02a")):
            ax[0].plot(100 * c["eps_a"], c["sin_phi"], label=lab)
            ax[1].plot(100 * c["eps_a"], 100 * c["eps_v"], label=lab)
            ax[2].plot(100 * c["eps_a"], c["sxx"] / sigma0, label=lab)
        for a, yl in zip(ax, ("sin phi = q/p", "eps_v (%)", "sigma_xx / sigma0")):
            a.set_xlabel("eps_a (%)")
            a.set_ylabel(yl)
            a.grid(alpha=0.3)
        ax[0].legend()
        fig.tight_layout()
        fig.savefig(os.path.join(out, "curves.png"), dpi=110)
    except ImportError:
        pass
    print(json.dumps({k: v for k, v in res.items() if k != "yade_mapping"}, indent=1))
    sys.exit(0 if (res["pass"] or not check) else 1)


if __name__ == "__main__":
    main()
