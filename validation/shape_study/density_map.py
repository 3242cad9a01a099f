#!/usr/bin/python3.11
"""The strength-density map (issue 35): phi_max (and dilation at 18 %) against the solid fraction at
shear start, one curve per series, the paper's 1 MPa values as horizontal lines; each series' e_min
and e_max, the relative density of every run, where the paper's rows sit on the map, and the
stiffness-level axis kappa = kn / sigma3.

    /usr/bin/python3.11 -m validation.shape_study.density_map --work /work/study --seeds 1-3 \\
        --points corners_densest,corners_cmu0.05,corners_cmu0.1,corners_cmu0.2,corners,corners_literal \\
        [--kappa-points corners_kappa600,corners,corners_kappa8000,corners_kappa24500] \\
        --out docs/shape_study/density_map

Reads the study's runs (study.py run); every valid run is one point (invalid runs are listed, never
plotted or averaged). Writes OUT.png (phi_max and dilation panels), OUT.csv (every run), OUT_levels.csv
(mean +- s.e. per point and series, with D_r), OUT_paper.csv (the paper's rows placed on the map),
and with --kappa-points OUT_kappa.png / OUT_kappa.csv.

e_min and e_max, the 2-D analogue of the maximum/minimum density tests (ASTM D4253 / D4254), measured
at shear start (sigma3, after consolidation), void ratio e = (1 - solid fraction) / solid fraction:
  - e_min: the densest state, friction off in stages 1-3 (DENSEST_POINT): what vibration does in the
    maximum-density test, removing friction's arching so the grains reach the shape's close packing;
  - e_max: the loosest state, the test's friction (mu 0.5) in every stage (LOOSEST_POINT): the
    minimum-density test's deposition with friction active, the loosest this protocol reaches at mu.
Both are means over the seeds given. D_r = (e_max - e) / (e_max - e_min).
"""
import argparse
import csv
import json
import math
import statistics
import sys
from pathlib import Path

from validation.shape_study import study  # the runs' reader and the seeds' syntax

# Tables 2 and 3 of the seed paper at sigma3 = 1 MPa, mu = 0.5 (shared/seed-paper.txt).
PAPER = {"high": (41.5, 6.2), "medium": (36.8, 5.5), "round": (30.4, 3.9)}
STYLE = {"disc": ("k", "o", ":"), "round": ("tab:blue", "s", "-"), "medium": ("tab:green", "^", "--"),
         "high": ("tab:red", "D", "-.")}
DENSEST_POINT, LOOSEST_POINT = "corners_densest", "corners_literal"


def rows(work, points, seeds):
    out, invalid = [], []
    for p in points:
        c = study.config(p)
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
                out.append({"point": p, "series": series, "seed": sd, "kappa": c["kn"] / c["sigma3"],
                            "solid_fraction": r["sf"], "void_ratio": (1.0 - r["sf"]) / r["sf"],
                            "phi_max_deg": r["phi"], "phi_max_smoothed_deg": r["phi_smoothed"],
                            "dilation_18_pct": r["d18"], "phi_residual_deg": r["residual"],
                            "eps_a_peak_pct": 100.0 * peak if peak is not None else float("nan")})
    return out, invalid


def mean_se(values):
    v = [x for x in values if x is not None and math.isfinite(x)]
    if not v:
        return float("nan"), float("nan")
    return statistics.fmean(v), (statistics.stdev(v) / math.sqrt(len(v)) if len(v) > 1 else float("nan"))


def void_ratio_limits(table):
    """Per series: (e_min, e_max) as means over seeds of the densest and loosest points' runs."""
    limits = {}
    for series in study.SERIES:
        e_min = mean_se([r["void_ratio"] for r in table if r["series"] == series and r["point"] == DENSEST_POINT])[0]
        e_max = mean_se([r["void_ratio"] for r in table if r["series"] == series and r["point"] == LOOSEST_POINT])[0]
        if math.isfinite(e_min) and math.isfinite(e_max):
            limits[series] = (e_min, e_max)
    return limits


def relative_density(limits, series, e):
    if series not in limits:
        return float("nan")
    e_min, e_max = limits[series]
    return (e_max - e) / (e_max - e_min)


def levels(table, limits):
    """Mean +- s.e. over seeds per (point, series)."""
    out = []
    for key in dict.fromkeys((r["point"], r["series"]) for r in table):
        runs = [r for r in table if (r["point"], r["series"]) == key]
        row = {"point": key[0], "series": key[1], "seeds": len(runs), "kappa": runs[0]["kappa"]}
        for name in ("solid_fraction", "void_ratio", "phi_max_deg", "phi_max_smoothed_deg", "dilation_18_pct",
                     "phi_residual_deg", "eps_a_peak_pct"):
            row[name], row[name + "_se"] = mean_se([r[name] for r in runs])
        row["relative_density"] = relative_density(limits, key[1], row["void_ratio"])
        out.append(row)
    return out


def crossing(points, target):
    """The abscissa where the piecewise-linear curve through points (x sorted) first reaches target;
    None when the curve does not reach it (the paper's value lies outside the series' range)."""
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        if (y0 - target) * (y1 - target) <= 0 and y0 != y1:
            return x0 + (target - y0) * (x1 - x0) / (y1 - y0)
    return None


def place_paper(level_rows, limits, kappa):
    """Per series: the solid fraction (and D_r) at which the map's mean curve gives the paper's
    phi_max and its dilation at 18 %, at the stiffness level kappa."""
    out = []
    for series, (phi, dil) in PAPER.items():
        lv = sorted((r for r in level_rows if r["series"] == series and abs(r["kappa"] - kappa) < 1e-6 * kappa),
                    key=lambda r: r["solid_fraction"])
        if not lv:
            continue
        row = {"series": series, "paper_phi_max_deg": phi, "paper_dilation_18_pct": dil,
               "map_solid_fraction_range": f"{lv[0]['solid_fraction']:.3f}-{lv[-1]['solid_fraction']:.3f}",
               "map_phi_max_range_deg": f"{min(r['phi_max_deg'] for r in lv):.1f}-{max(r['phi_max_deg'] for r in lv):.1f}"}
        for name, target, column in (("phi", phi, "phi_max_deg"), ("dilation", dil, "dilation_18_pct")):
            sf = crossing([(r["solid_fraction"], r[column]) for r in lv], target)
            row[f"solid_fraction_for_{name}"] = sf if sf is not None else float("nan")
            # Outside the series' reachable range: say on which side, not only "nan".
            values = [r[column] for r in lv]
            row[f"{name}_reach"] = ("within" if sf is not None else
                                    "above the densest state" if target > max(values) else
                                    "below the loosest state" if target < min(values) else "not monotonic")
            e = (1.0 - sf) / sf if sf is not None else float("nan")
            row[f"relative_density_for_{name}"] = relative_density(limits, series, e)
        out.append(row)
    return out


def write_csv(path, table):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()) if table else ["point"])
        w.writeheader()
        w.writerows(table)


LABELS = {"phi_max_deg": r"$\phi_{max}$ (°)", "dilation_18_pct": "dilation at 18 % (%)",
          "solid_fraction": "solid fraction at shear start", "kappa": r"stiffness level $\kappa = k_n / \sigma_3$"}


def plot_levels(level_rows, path, title, x_key, columns, log_x=False):
    """One panel per column against x_key, one curve per series with its s.e. bars (both axes where
    the abscissa has one), and the paper's 1 MPa values as horizontal lines on phi_max and dilation."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    se = lambda r, key: r[key + "_se"] if math.isfinite(r.get(key + "_se", float("nan"))) else 0.0
    fig, ax = plt.subplots(1, len(columns), figsize=(5 * len(columns), 4))
    for series in study.SERIES:
        lv = sorted((r for r in level_rows if r["series"] == series), key=lambda r: r[x_key])
        if not lv:
            continue
        colour, marker, line = STYLE[series]
        x = [r[x_key] for r in lv]
        xerr = [se(r, x_key) for r in lv]
        for panel, column in zip(ax, columns):
            panel.errorbar(x, [r[column] for r in lv], xerr=xerr, yerr=[se(r, column) for r in lv], marker=marker,
                           ls=line, color=colour, label=series, capsize=2)
            if series in PAPER and column in ("phi_max_deg", "dilation_18_pct"):
                paper = PAPER[series][0 if column == "phi_max_deg" else 1]
                panel.axhline(paper, color=colour, lw=0.8, ls=":",
                              label=f"paper {series} (1 MPa)" if column == "phi_max_deg" else None)
    for panel, column in zip(ax, columns):
        if log_x:
            panel.set_xscale("log")
        panel.set_xlabel(LABELS[x_key])
        panel.set_ylabel(LABELS[column])
        panel.grid(True, alpha=0.3)
    ax[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--work", default="runs/shape_study")
    ap.add_argument("--points", required=True)
    ap.add_argument("--kappa-points", default="", help="points of the stiffness-level axis (comma separated)")
    ap.add_argument("--seeds", default="1-3")
    ap.add_argument("--out", required=True, help="stem of the files written")
    a = ap.parse_args()
    seeds = study.parse_seeds(a.seeds)
    work, out = Path(a.work), Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    table, invalid = rows(work, a.points.split(","), seeds)
    limits = void_ratio_limits(table)
    for r in table:
        r["relative_density"] = relative_density(limits, r["series"], r["void_ratio"])
    level_rows = levels(table, limits)
    paper = place_paper(level_rows, limits, study.BASE["kn"] / study.BASE["sigma3"])
    write_csv(out.with_suffix(".csv"), table)
    write_csv(out.parent / f"{out.name}_levels.csv", level_rows)
    write_csv(out.parent / f"{out.name}_paper.csv", paper)
    plot_levels(level_rows, out.with_suffix(".png"),
                f"strength-density map, 400 grains, corners clumps, seeds {a.seeds} ({len(table)} valid runs)",
                "solid_fraction", ("phi_max_deg", "dilation_18_pct"))
    print(f"density_map: {len(table)} valid runs -> {out.with_suffix('.png')}, {out.with_suffix('.csv')}")
    for series, (e_min, e_max) in limits.items():
        print(f"density_map: {series}: e_min {e_min:.4f} (sf {1 / (1 + e_min):.3f}), e_max {e_max:.4f} (sf {1 / (1 + e_max):.3f})")
    for p in paper:
        print("density_map: paper", p["series"], {k: (round(v, 3) if isinstance(v, float) else v) for k, v in p.items()})
    if a.kappa_points:
        ktable, kinvalid = rows(work, a.kappa_points.split(","), seeds)
        invalid += [i for i in kinvalid if i not in invalid]
        klevels = levels(ktable, limits)
        write_csv(out.parent / f"{out.name}_kappa.csv", klevels)
        plot_levels(klevels, out.parent / f"{out.name}_kappa.png",
                    f"stiffness level, 400 grains, corners clumps, campaign preparation, seeds {a.seeds}",
                    "kappa", ("phi_max_deg", "dilation_18_pct", "solid_fraction"), log_x=True)
        print(f"density_map: kappa axis, {len(ktable)} valid runs -> {out.name}_kappa.png")
    for i in invalid:
        print("density_map: invalid, not plotted:", *i)
    return 0


if __name__ == "__main__":
    sys.exit(main())
