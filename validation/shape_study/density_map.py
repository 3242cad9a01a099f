#!/usr/bin/python3.11
"""The strength-density map (issue 35): phi_max (and dilation at 18 %) against the solid fraction at
shear start, one curve per series, the paper's 1 MPa values as horizontal lines.

    /usr/bin/python3.11 -m validation.shape_study.density_map --work /work/study --seeds 1-3 \\
        --points corners_densest,corners_cmu0.05,corners_cmu0.1,corners_cmu0.2,corners,corners_literal \\
        --out docs/shape_study/density_map

Reads the study's runs (study.py run); every valid run is one point (invalid runs are listed, never
plotted). Writes OUT.png (phi_max and dilation panels) and OUT.csv (the table behind it).
"""
import argparse
import csv
import json
import sys
from pathlib import Path

from validation.shape_study import study  # the runs' reader and the seeds' syntax

# Tables 2 and 3 of the seed paper at sigma3 = 1 MPa, mu = 0.5 (shared/seed-paper.txt).
PAPER = {"high": (41.5, 6.2), "medium": (36.8, 5.5), "round": (30.4, 3.9)}
STYLE = {"disc": ("k", "o", ":"), "round": ("tab:blue", "s", "-"), "medium": ("tab:green", "^", "--"),
         "high": ("tab:red", "D", "-.")}


def rows(work, points, seeds):
    out, invalid = [], []
    for p in points:
        for series in study.SERIES:
            for sd in seeds:
                r = study.read(work, p, series, sd)
                if r is None:
                    continue
                if not r["valid"]:
                    invalid.append((p, series, sd, "; ".join(r.get("reasons", []))[:120]))
                    continue
                summary = json.loads((study.run_dir(work, p, series, sd) / "summary.json").read_text())
                peak = summary.get("eps_a_at_peak")
                out.append({"point": p, "series": series, "seed": sd, "solid_fraction": r["sf"],
                            "phi_max_deg": r["phi"], "phi_max_smoothed_deg": r["phi_smoothed"],
                            "dilation_18_pct": r["d18"], "phi_residual_deg": r["residual"],
                            "eps_a_peak_pct": 100.0 * peak if peak is not None else float("nan")})
    return out, invalid


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--work", default="runs/shape_study")
    ap.add_argument("--points", required=True)
    ap.add_argument("--seeds", default="1-3")
    ap.add_argument("--out", required=True, help="stem of the .png and .csv written")
    a = ap.parse_args()
    table, invalid = rows(Path(a.work), a.points.split(","), study.parse_seeds(a.seeds))
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out.with_suffix(".csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()) if table else ["point"])
        w.writeheader()
        w.writerows(table)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for series in study.SERIES:
        pts = sorted((r["solid_fraction"], r["phi_max_deg"], r["dilation_18_pct"]) for r in table if r["series"] == series)
        if not pts:
            continue
        colour, marker, line = STYLE[series]
        ax[0].plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, ls=line, color=colour, label=series)
        ax[1].plot([p[0] for p in pts], [p[2] for p in pts], marker=marker, ls=line, color=colour, label=series)
        if series in PAPER:
            ax[0].axhline(PAPER[series][0], color=colour, lw=0.8, ls=":", label=f"paper {series} (1 MPa)")
            ax[1].axhline(PAPER[series][1], color=colour, lw=0.8, ls=":")
    ax[0].set_ylabel(r"$\phi_{max}$ (°)")
    ax[1].set_ylabel("dilation at 18 % (%)")
    for x in ax:
        x.set_xlabel("solid fraction at shear start")
        x.grid(True, alpha=0.3)
    ax[0].legend(fontsize=7)
    fig.suptitle(f"strength-density map, 400 grains, corners clumps, seeds {a.seeds} ({len(table)} valid runs)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out.with_suffix(".png"), dpi=150)
    print(f"density_map: {len(table)} valid runs -> {out.with_suffix('.png')}, {out.with_suffix('.csv')}")
    for i in invalid:
        print("density_map: invalid, not plotted:", *i)
    return 0


if __name__ == "__main__":
    sys.exit(main())
