#!/usr/bin/python3.11
"""Old (greedy) against new (corners) decomposition of the 16-grain library, per series (issue 19).

  decomposition_table.py [--clump2d build/bin/clump2d] [--out docs/shapes] [--study /work/study]

Runs `clump2d shapes decompose` with the settings of the previous campaign (greedy, fidelity 0.02,
min_radius 0.03) and of the chosen one (corners, fidelity 0.02, min_radius 0.015), and writes
decomposition.md (circles per grain, roundness of outline and clump, roundness error, Hausdorff
distance, grains meeting all descriptor tolerances, cost per step) and one SVG picture per series
and method. The cost column is measured, not modelled: CPU seconds of the shape study's 400-grain
runs of the same series (study.py, points base and corners, when --study holds them).
"""
from __future__ import annotations

import argparse
import csv
import json
import subprocess
from pathlib import Path

METHODS = {"greedy (previous)": ("greedy", 0.02, 0.03, "base"),
           "corners (chosen)": ("corners", 0.02, 0.015, "corners")}
SERIES = ("high", "medium", "round")


def decompose(clump2d: str, series: str, method: str, fid: float, rmin: float, out: Path) -> list[dict]:
    table = out / f"{series}_{method}.csv"
    subprocess.run([clump2d, "shapes", "decompose", "--library", "cases/shapes", "--series", series,
                    "--method", method, "--fidelity", str(fid), "--min-radius", str(rmin),
                    "--table", str(table), "--svg", str(out / f"{series}_{method}.svg"), "--columns", "4"],
                   check=True, stdout=subprocess.DEVNULL)
    with open(table) as f:
        return list(csv.DictReader(f))


def study_cpu(study: Path, point: str, series: str) -> float | None:
    """Mean CPU seconds per 400-grain run of the study, from each run's timing.json."""
    vals = []
    for d in sorted((study / "out" / point).glob(f"{series}_s*")):
        t = d / "timing.json"
        if t.exists():
            vals.append(json.loads(t.read_text()).get("cpu_time_s"))
    vals = [v for v in vals if v]
    return sum(vals) / len(vals) if vals else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--clump2d", default="build/bin/clump2d")
    ap.add_argument("--out", type=Path, default=Path("docs/shapes"))
    ap.add_argument("--study", type=Path, default=Path("/work/study"))
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for s in SERIES:
        for label, (m, fid, rmin, point) in METHODS.items():
            g = decompose(a.clump2d, s, m, fid, rmin, a.out)
            n = len(g)
            mean = lambda k: sum(float(r[k]) for r in g) / n
            rerr = sum(abs(float(r["clump_roundness"]) - float(r["outline_roundness"])) / float(r["outline_roundness"]) for r in g) / n
            met = sum(r["descriptors_met"] == "1" for r in g)
            cpu = study_cpu(a.study, point, s)
            rows.append((s, label, mean("circles"), mean("outline_roundness"), mean("clump_roundness"), 100 * rerr,
                         max(float(r["hausdorff_rel"]) for r in g), mean("outline_angularity"), mean("clump_angularity"),
                         met, n, cpu, f"{s}_{m}.svg"))
    md = ["# Decomposition of the 16-grain library: greedy (previous campaign) against corners (chosen)", "",
          "Written by `validation/shape_study/decomposition_table.py` (re-run it; do not edit by hand).",
          "Roundness is Wadell's (mean over the 16 grains), angularity the normalised bending energy;",
          "'roundness error' is the mean relative |clump − outline| / outline; Hausdorff is the largest",
          "over the grains, as a fraction of d_eq; 'descriptors kept' counts grains whose roundness,",
          "angularity and convexity are all within 10 % of the outline's. The cost column is the mean CPU",
          "time of one 400-grain shape-study run of that series (all four stages, 1 MPa, 20 % axial",
          "strain; validation/shape_study/study.py points base and corners): the price per step scales",
          "with the circles per grain.", "",
          "| series | decomposition | circles/grain | outline roundness | clump roundness | roundness error (%) | max Hausdorff / d_eq | outline angularity | clump angularity | descriptors kept | CPU s per 400-grain run | picture |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        cpu = f"{r[11]:.0f}" if r[11] else "–"
        md.append(f"| {r[0]} | {r[1]} | {r[2]:.1f} | {r[3]:.3f} | {r[4]:.3f} | {r[5]:.0f} | {r[6]:.4f} | {r[7]:.2f} | {r[8]:.2f} | {r[9]}/{r[10]} | {cpu} | [{r[12]}]({r[12]}) |")
    (a.out / "decomposition.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
