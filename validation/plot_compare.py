#!/usr/bin/python3.11
"""Overlay plots for `clump2d compare`: sin(phi_mob) and eps_v against eps_a for every run it
compared (shear stage, the runs' own rows, not the resampled grid), one colour per engine label,
and, for labels with several runs (ensembles), the mean curve and the band mean +- k sd from
curves.csv. Writes sin_phi.png and eps_v.png into the compare output directory.

  /usr/bin/python3.11 validation/plot_compare.py COMPARE_OUT_DIR

Runs on Debian's /usr/bin/python3.11 with python3-matplotlib (not the pyenv python3 on PATH).
"""
from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def shear(run_dir: Path):
    xs, ss, vs = [], [], []
    with (run_dir / "series.csv").open() as f:
        for r in csv.DictReader(f):
            if r.get("stage") != "shear":
                continue
            try:
                x, s, v = float(r["eps_a"]), float(r["sin_phi"]), float(r["eps_v"])
            except (TypeError, ValueError):
                continue
            if all(math.isfinite(t) for t in (x, s, v)):
                xs.append(x)
                ss.append(s)
                vs.append(v)
    order = sorted(range(len(xs)), key=lambda i: xs[i])
    return [xs[i] for i in order], [ss[i] for i in order], [vs[i] for i in order]


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = Path(argv[1])
    meta = json.loads((out / "compare.json").read_text())
    k = meta["settings"]["band_sigma"]
    labels = []
    for r in meta["runs"]:
        if r["label"] not in labels:
            labels.append(r["label"])
    cmap = plt.get_cmap("tab10")
    colour = {lab: cmap(i % 10) for i, lab in enumerate(labels)}
    styles = ["-", "--", ":", "-."]

    curves = {}
    with (out / "curves.csv").open() as f:
        rows = list(csv.DictReader(f))
    if rows:
        for key in rows[0]:
            curves[key] = [float(r[key]) if r[key] != "" else float("nan") for r in rows]

    ensembles = {g["label"]: g for g in meta.get("groups", []) if len(g["members"]) > 1} if meta.get("ensembles") else {}
    for quantity, ylabel, fname, scale in (("sin_phi", r"$\sin\phi_{mob}$", "sin_phi.png", 1.0),
                                           ("eps_v", r"$\varepsilon_v$ (%), dilation positive", "eps_v.png", 100.0)):
        fig, ax = plt.subplots(figsize=(7.0, 4.8))
        count = {lab: 0 for lab in labels}
        for r in meta["runs"]:
            x, s, v = shear(Path(r["dir"]))
            y = s if quantity == "sin_phi" else v
            lab = r["label"]
            ls = styles[count[lab] % len(styles)]
            count[lab] += 1
            alpha = 0.45 if lab in ensembles else 1.0
            ax.plot([100 * t for t in x], [scale * t for t in y], ls, color=colour[lab], lw=1.0, alpha=alpha,
                    label=f"{r['name']} ({lab})")
        for lab, g in ensembles.items():
            m = curves.get(f"group:{lab}:{quantity}_mean")
            sd = curves.get(f"group:{lab}:{quantity}_sd")
            if not m:
                continue
            x = [100 * t for t in curves["eps_a"]]
            lo = [scale * (a - k * b) for a, b in zip(m, sd)]
            hi = [scale * (a + k * b) for a, b in zip(m, sd)]
            ax.fill_between(x, lo, hi, color=colour[lab], alpha=0.2, lw=0, label=f"{lab} mean ± {k:g} sd")
            ax.plot(x, [scale * t for t in m], "-", color=colour[lab], lw=2.2, label=f"{lab} mean (n={len(g['members'])})")
        ax.set_xlabel(r"$\varepsilon_a$ (%)")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
        fig.tight_layout()
        # savefig writes through whatever the name is: a device, pipe or link is refused (exit 2;
        # clump2d compare checks these names before it starts, this is the script's own guard).
        target = out / fname
        if (target.exists() or target.is_symlink()) and not (target.is_file() and not target.is_symlink()):
            print(f"clump2d: error: {target}: key '--out': output is not a regular file: an output replaces only a "
                  f"regular file", file=sys.stderr)
            return 2
        fig.savefig(target, dpi=120)
        plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
