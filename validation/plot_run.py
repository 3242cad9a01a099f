#!/usr/bin/python3.11
"""Plots of clump2d run directories (any engine): the biaxial test's shear stage against eps_a and
its stress path.

Usage: plot_run.py RUN_DIR [RUN_DIR ...] [--out DIR]

Writes, into RUN_DIR (one run) or --out (several runs overlaid; default the first run directory):
  sin_phi   sin(phi_mob) = q/p against eps_a
  eps_v     eps_v (dilation positive) against eps_a
  q         q = (s1 - s3)/2 against eps_a
  pq        the stress path q against p (consolidation and shear rows), with q = p sin(phi_max)
each as .png (300 dpi) and .svg (text kept as text, so captions and legends stay editable and
searchable). Every legend entry names the run's series, sigma3 and engine, read from summary.json
(sigma0_Pa, grain_types, engine / version); a run whose summary says "valid": false is labelled
[INVALID], warned about on stderr and the figures carry an INVALID watermark.
Needs Debian's python3-matplotlib (run with /usr/bin/python3.11); no other dependency.
"""
import csv
import json
import math
import os
import stat
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
matplotlib.rcParams["svg.fonttype"] = "none"  # SVG text as <text>, not paths
import matplotlib.pyplot as plt  # noqa: E402

DPI = 300
SERIES = ("high", "medium", "round", "disc")
MPA = 1e-6  # Pa -> MPa


def read_summary(run_dir):
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def rows(run_dir):
    """(shear, path): shear-stage rows and consolidation + shear rows, each a dict of float columns."""
    if not os.path.exists(os.path.join(run_dir, "series.csv")) and os.path.exists(os.path.join(run_dir, "failure.json")):
        with open(os.path.join(run_dir, "failure.json")) as f:
            reason = json.load(f).get("reason", "numerical failure")
        raise SystemExit(f"plot_run: {run_dir}: the run failed and has no results ({reason})")
    shear, path = [], []
    with open(os.path.join(run_dir, "series.csv"), newline="") as f:
        for r in csv.DictReader(f):
            try:
                v = {k: float(r[k]) for k in ("eps_a", "eps_v", "sin_phi", "p", "q")}
            except (KeyError, TypeError, ValueError):
                continue
            if not all(math.isfinite(x) for x in v.values()):
                continue  # other engines write nan where they have no value
            if r["stage"] == "shear":
                shear.append(v)
            if r["stage"] in ("consolidate", "shear"):
                path.append(v)
    if not shear:
        raise SystemExit(f"plot_run: {run_dir}/series.csv has no shear-stage rows")
    shear.sort(key=lambda v: v["eps_a"])
    return shear, path


def invalid_reasons(summary):
    """The reasons summary.json gives for "valid": false ([] for a valid run or no summary)."""
    return [] if summary.get("valid", True) else (summary.get("invalid_reasons") or ["invalid"])


def engine_name(summary):
    """As `clump2d compare` labels engines: summary "engine" (LIGGGHTS), "version" "yade ..." (YADE),
    else the native engine and its version."""
    if summary.get("engine"):
        return " ".join(str(summary["engine"]).split("(")[0].split()[:2])
    version = str(summary.get("version", ""))
    if version.lower().startswith("yade"):
        return "YADE " + version.split(None, 1)[1] if " " in version else "YADE"
    return "clump2d " + version if version else "clump2d"


def series_name(summary, run_dir):
    """The shape series: from the grain type names (<shape>_<series>_...), else from the scene name."""
    found = {t.split("_")[1] for t in summary.get("grain_types", []) if t.count("_") >= 1}
    found &= set(SERIES)
    if len(found) == 1:
        return found.pop()
    if len(found) > 1:
        return "+".join(sorted(found))
    scene = str(summary.get("scene", os.path.basename(os.path.normpath(run_dir))))
    for s in SERIES:
        if s in scene.split("_") or scene.startswith(s):
            return s
    return "series ?"


def label(run_dir, summary):
    """Legend entry: series, sigma3, engine (and the run's name when it says more)."""
    s3 = summary.get("sigma0_Pa")
    parts = [series_name(summary, run_dir), f"σ3 = {s3 * MPA:g} MPa" if s3 is not None else "σ3 ?",
             engine_name(summary)]
    name = os.path.basename(os.path.normpath(run_dir))
    text = ", ".join(parts) + f" — {name}"
    if summary.get("phi_max_deg") is not None:
        text += f" (φ_max {summary['phi_max_deg']:.1f}°)"
    return text + (" [INVALID]" if invalid_reasons(summary) else "")


def watermark(ax, text, colour):
    """A run that is not a result must not pass for one on a slide."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=36, color=colour,
            alpha=0.35, rotation=25, weight="bold", zorder=0)


def refuse_non_regular(path):
    """savefig opens the path and writes through it: a device, pipe or link named like a figure
    would be written into (docs/exit-codes.md: an output replaces only a regular file)."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    if not stat.S_ISREG(mode):
        print(f"clump2d: error: {path}: key '--out': output is not a regular file (a device, pipe, socket, "
              f"directory or symbolic link): an output replaces only a regular file", file=sys.stderr)
        sys.exit(2)


def save(fig, out, stem):
    paths = []
    for ext in ("png", "svg"):
        p = os.path.join(out, f"{stem}.{ext}")
        refuse_non_regular(p)
        fig.savefig(p, dpi=DPI)
        paths.append(p)
    plt.close(fig)
    return paths


def main(argv):
    out = None
    runs = []
    i = 0
    while i < len(argv):
        if argv[i] == "--out":
            out = argv[i + 1]
            i += 2
        else:
            runs.append(argv[i])
            i += 1
    if not runs:
        raise SystemExit(__doc__)
    out = out or runs[0]
    os.makedirs(out, exist_ok=True)
    data = []
    for r in runs:
        summary = read_summary(r)
        shear, path = rows(r)
        data.append({"label": label(r, summary), "summary": summary, "shear": shear, "path": path})
        if invalid_reasons(summary):
            print(f"plot_run: WARNING: {r} is not a valid result: {'; '.join(invalid_reasons(summary))}", file=sys.stderr)
    invalid = any(invalid_reasons(d["summary"]) for d in data)
    colours = [plt.get_cmap("tab10")(k % 10) for k in range(len(data))]
    written = []
    for stem, ylabel, y in (
            ("sin_phi", r"$\sin\phi_{mob} = (\sigma_1-\sigma_3)/(\sigma_1+\sigma_3)$", lambda v: v["sin_phi"]),
            ("eps_v", r"$\varepsilon_v$ (%), dilation positive", lambda v: 100 * v["eps_v"]),
            ("q", r"$q = (\sigma_1-\sigma_3)/2$ (MPa)", lambda v: MPA * v["q"])):
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        for d, c in zip(data, colours):
            ax.plot([100 * v["eps_a"] for v in d["shear"]], [y(v) for v in d["shear"]], lw=1.1, color=c, label=d["label"])
        ax.set_xlabel(r"$\varepsilon_a$ (%), shear stage")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        if invalid:
            watermark(ax, "INVALID RESULT", "red")
        fig.tight_layout()
        written += save(fig, out, stem)
    # The stress path through consolidation (q ~ 0, p -> sigma3) and shear, and each run's failure
    # line q = p sin(phi_max): the path should touch it at the peak.
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for d, c in zip(data, colours):
        ax.plot([MPA * v["p"] for v in d["path"]], [MPA * v["q"] for v in d["path"]], lw=1.1, color=c, label=d["label"])
        peak = max(d["shear"], key=lambda v: v["sin_phi"])
        ax.plot([0, 1.15 * MPA * peak["p"]], [0, 1.15 * MPA * peak["p"] * peak["sin_phi"]], ":", lw=0.9, color=c)
        ax.plot([MPA * peak["p"]], [MPA * peak["q"]], "o", ms=3.5, color=c)
    ax.plot([], [], ":", color="0.3", label=r"q = p sin φ_max (dotted), ● peak")
    ax.set_xlabel(r"$p = (\sigma_1+\sigma_3)/2$ (MPa)")
    ax.set_ylabel(r"$q = (\sigma_1-\sigma_3)/2$ (MPa)")
    ax.set_xlim(left=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    if invalid:
        watermark(ax, "INVALID RESULT", "red")
    fig.tight_layout()
    written += save(fig, out, "pq")
    print("\n".join(written))


if __name__ == "__main__":
    main(sys.argv[1:])
