#!/usr/bin/python3.11
"""accuracy.png from the tables `clump2d bench accuracy --out DIR` writes (DIR/accuracy_fidelity.csv,
DIR/accuracy_timestep.csv): phi_max, cost and shape error against circles per grain for each series
(pure discs as a horizontal line), and the timestep ladder (energy error, phi_max change, cost).

    /usr/bin/python3.11 validation/plot_accuracy.py DIR
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [{k: (float(v) if k not in ("series",) and v not in ("", "nan") else (v if k == "series" else math.nan))
                 for k, v in r.items()} for r in csv.DictReader(f)]


def main():
    d = sys.argv[1]
    fid = read(os.path.join(d, "accuracy_fidelity.csv"))
    ts = read(os.path.join(d, "accuracy_timestep.csv"))
    fig, ax = plt.subplots(2, 2, figsize=(11, 8.5))
    colours = {"high": "C3", "medium": "C1", "round": "C0"}
    disc = [r for r in fid if r["series"] == "disc"]
    for s in ("high", "medium", "round"):
        rows = sorted([r for r in fid if r["series"] == s], key=lambda r: r["circles_per_grain"])
        if not rows:
            continue
        x = [r["circles_per_grain"] for r in rows]
        c = colours[s]
        ax[0, 0].plot(x, [r["phi_max_deg"] for r in rows], "o-", color=c, label=s)
        conv = [r for r in rows if r["converged_rung"] == 1]
        if conv:
            ax[0, 0].plot([conv[0]["circles_per_grain"]], [conv[0]["phi_max_deg"]], "k*", ms=14)
        ax[0, 1].plot(x, [r["cost_rel_first"] for r in rows], "o-", color=c, label=s)
        ax[1, 0].plot(x, [r["hausdorff_rel"] for r in rows], "o-", color=c, label=s + " Hausdorff / d_eq")
        ax[1, 0].plot(x, [r["roundness_error"] for r in rows], "s--", color=c, label=s + " |roundness error|")
        ax[1, 0].plot(x, [abs(1 - r["area_ratio"]) for r in rows], "^:", color=c, label=s + " |1 - area ratio|")
    if disc:
        ax[0, 0].axhline(disc[0]["phi_max_deg"], color="k", ls=":", label="pure discs")
    ax[0, 0].set(xscale="log", xlabel="circles per grain", ylabel="φ_max (°)",
                 title="peak friction angle (★: converged within 0.5°)")
    ax[0, 0].legend(fontsize=8)
    ax[0, 1].set(xscale="log", yscale="log", xlabel="circles per grain", ylabel="CPU per % strain / first rung",
                 title="cost of the shear stage")
    ax[0, 1].legend(fontsize=8)
    ax[1, 0].set(xscale="log", yscale="log", xlabel="circles per grain", ylabel="error", title="shape error")
    ax[1, 0].legend(fontsize=6, ncol=1)
    if ts:
        ts = sorted(ts, key=lambda r: r["safety"])
        x = [r["safety"] for r in ts]
        a = ax[1, 1]
        a.plot(x, [max(abs(r["energy_error_max_abs"]), 1e-16) for r in ts], "o-", color="C2", label="max |energy error|")
        a.set(xlabel="safety factor (dt / dt_crit)", ylabel="energy-balance error", yscale="log",
              title="timestep ladder (%s, %d circles/grain budget)" % (ts[0]["series"], ts[0]["rung"]))
        b = a.twinx()
        b.plot(x, [r["delta_phi_vs_smallest_deg"] for r in ts], "s--", color="C4", label="Δφ_max vs smallest (°)")
        b.plot(x, [r["cost_rel_ref"] for r in ts], "^:", color="C5", label="cost vs safety 0.5")
        b.set_ylabel("Δφ_max (°) / relative cost")
        h1, l1 = a.get_legend_handles_labels()
        h2, l2 = b.get_legend_handles_labels()
        a.legend(h1 + h2, l1 + l2, fontsize=8)
    else:
        ax[1, 1].set_visible(False)
    fig.tight_layout()
    out = os.path.join(d, "accuracy.png")
    if os.path.lexists(out) and (os.path.islink(out) or not os.path.isfile(out)):
        # savefig writes through a device, pipe or link: an output replaces only a regular file.
        sys.exit(f"clump2d: error: {out}: key '--out': output is not a regular file: an output replaces only a regular file")
    fig.savefig(out, dpi=80)
    print("plot_accuracy: wrote", out)


if __name__ == "__main__":
    main()
