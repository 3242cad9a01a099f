#!/usr/bin/python3.11
"""Compares two biaxial runs (native and LIGGGHTS, or any two series.csv with the native columns)
on the shear stage: peak sin(phi), RMS difference of sin(phi) on a common axial-strain grid, and
the volumetric strain at the end strain. Prints JSON; exits 1 when a --max-* bound is exceeded.

  compare_series.py NATIVE_DIR LIGGGHTS_DIR [--strain 0.1] [--max-peak 0.02] [--max-rms 0.03]
                    [--max-epsv 0.005]
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np


def shear_rows(run: Path, stress: str = "love"):
    """Shear-stage rows; stress "love" reads sin_phi and sxx, "wall" recomputes sin_phi from the
    wall stresses sxx_wall, syy_wall (the only stress of LIGGGHTS setup b)."""
    eps_a, sin_phi, eps_v, sxx = [], [], [], []
    with (run / "series.csv").open() as f:
        for r in csv.DictReader(f):
            if r["stage"] != "shear":
                continue
            if stress == "wall":
                sx, sy = float(r["sxx_wall"]), float(r["syy_wall"])
                if math.isnan(sx) or math.isnan(sy) or sx + sy <= 0:
                    continue
                vals = [float(r["eps_a"]), abs(sx - sy) / (sx + sy), float(r["eps_v"]), sx]
            else:
                vals = [float(r[k]) for k in ("eps_a", "sin_phi", "eps_v", "sxx")]
            if any(math.isnan(v) for v in vals):
                continue
            eps_a.append(vals[0])
            sin_phi.append(vals[1])
            eps_v.append(vals[2])
            sxx.append(vals[3])
    order = np.argsort(eps_a, kind="stable")
    return (np.asarray(eps_a)[order], np.asarray(sin_phi)[order], np.asarray(eps_v)[order],
            np.asarray(sxx)[order])


def compare(native: Path, other: Path, strain: float, points: int = 201, stress: str = "love") -> dict:
    a = shear_rows(native, stress)
    b = shear_rows(other, stress)
    top = min(strain, a[0][-1], b[0][-1])
    grid = np.linspace(0.0, top, points)
    sa = np.interp(grid, a[0], a[1])
    sb = np.interp(grid, b[0], b[1])
    va = np.interp(top, a[0], a[2])
    vb = np.interp(top, b[0], b[2])
    # The peak within the compared strain range.
    ma, mb = a[0] <= top, b[0] <= top
    pa, pb = float(a[1][ma].max()), float(b[1][mb].max())
    return {
        "strain_compared": float(top),
        "sin_phi_peak_native": pa, "sin_phi_peak_other": pb, "d_sin_phi_peak": pb - pa,
        "eps_a_at_peak_native": float(a[0][ma][a[1][ma].argmax()]),
        "eps_a_at_peak_other": float(b[0][mb][b[1][mb].argmax()]),
        "rms_d_sin_phi": float(np.sqrt(np.mean((sb - sa) ** 2))),
        "max_abs_d_sin_phi": float(np.max(np.abs(sb - sa))),
        "eps_v_end_native": float(va), "eps_v_end_other": float(vb), "d_eps_v_end": float(vb - va),
        "lateral_stress_mean_native": float(a[3][ma].mean()), "lateral_stress_mean_other": float(b[3][mb].mean()),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("native", type=Path)
    ap.add_argument("other", type=Path)
    ap.add_argument("--strain", type=float, default=0.1)
    ap.add_argument("--stress", choices=["love", "wall"], default="love",
                    help="sin(phi) from the Love stress (default) or from the wall stresses")
    ap.add_argument("--max-peak", type=float)
    ap.add_argument("--max-rms", type=float)
    ap.add_argument("--max-epsv", type=float)
    args = ap.parse_args()
    r = compare(args.native, args.other, args.strain, stress=args.stress)
    print(json.dumps(r, indent=2))
    bad = []
    if args.max_peak is not None and abs(r["d_sin_phi_peak"]) > args.max_peak:
        bad.append("|d sin_phi_peak| %.4g > %.4g" % (abs(r["d_sin_phi_peak"]), args.max_peak))
    if args.max_rms is not None and r["rms_d_sin_phi"] > args.max_rms:
        bad.append("rms d sin_phi %.4g > %.4g" % (r["rms_d_sin_phi"], args.max_rms))
    if args.max_epsv is not None and abs(r["d_eps_v_end"]) > args.max_epsv:
        bad.append("|d eps_v| %.4g > %.4g" % (abs(r["d_eps_v_end"]), args.max_epsv))
    if r["strain_compared"] < 0.99 * args.strain:
        bad.append("a run stopped at eps_a %.4g < %.4g" % (r["strain_compared"], args.strain))
    for b in bad:
        print("compare_series: FAIL: " + b, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
