#!/usr/bin/python3.11
"""Plots of clump2d run directories (any engine): a biaxial test's shear stage against eps_a and
its stress path, or the time series of any run's observables.

Usage: plot_run.py RUN_DIR [RUN_DIR ...] [--out DIR] [--label TEXT ...] [--panels LIST]
                   [--smooth N] [--format LIST]

Panels (one figure each, into RUN_DIR for one run or --out for several runs overlaid; default the
first run directory):
  biaxial runs (series.csv has shear-stage rows), the default when every run has them:
    sin_phi   sin(phi_mob) = q/p against eps_a
    eps_v     eps_v (dilation positive) against eps_a
    q         q = (s1 - s3)/2 against eps_a
    pq        the stress path q against p: consolidation dashed, the shear stage solid from its
              start (triangle), q = p sin(phi_max) dotted, the peak (dot)
  any run, against time, the default for runs without a shear stage:
    energy        the energy ledger (kinetic, elastic, boundary, gravity work, dissipations, and
                  the ledger's error), J/m
    coordination  mean contacts per grain
    stress        sxx, syy, sxy, p, q (MPa), and the walls' sxx_wall, syy_wall where written
    unbalanced    unbalanced-force ratio (log scale)
  stage changes are dotted vertical lines named by the stage.
--panels LIST (comma separated) picks panels in that order; with two or more it also writes
  panels.<ext>, the panels as one figure labelled (a), (b), ...
--label TEXT, once per run in order: the legend entry (default: the run's series or mixture,
  sigma3 and engine from summary.json and assembly.csv, and its directory name). An invalid run
  is labelled [INVALID] whatever the label, warned about on stderr, and the figures carry an
  INVALID watermark.
--smooth N: each curve a centred moving average over N rows (odd, 1 .. 10001; the figures say
  so); peaks and failure lines come from the raw rows.
--format LIST: png (300 dpi), svg (text kept as text) and/or pdf (TrueType text); default png,svg.
Runs are told apart by colour and by line style. A value that is not finite (nan, inf) is drawn
as a gap and counted in a warning.
Exit 2 (message naming the key, nothing written): a run directory without series.csv, a panel
that needs a shear stage for a run without one, an unknown panel or format, --label given
another number of times than there are runs, a bad --smooth, an output that is not a regular
file. Needs Debian's python3-matplotlib (run with /usr/bin/python3.11).
"""
import csv
import json
import math
import os
import re
import stat
import sys

# matplotlib is imported once the command line, the runs and the outputs have passed, so that a
# refusal answers at once (docs/exit-codes.md: an input error before any real work).
plt = None


def import_matplotlib():
    global plt
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    matplotlib.rcParams["svg.fonttype"] = "none"  # SVG text as <text>, not paths
    matplotlib.rcParams["pdf.fonttype"] = 42  # TrueType in PDF: text stays text
    import matplotlib.pyplot

    plt = matplotlib.pyplot

DPI = 300
SERIES = ("high", "medium", "round", "disc")
MPA = 1e-6  # Pa -> MPa
STYLES = ["-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 1)), (0, (8, 2)), (0, (3, 1, 1, 1))]
BIAXIAL = ("sin_phi", "eps_v", "q", "pq")
ENERGY = ("kinetic", "elastic", "boundary_work", "gravity_work", "friction_dissipation", "viscous_dissipation",
          "local_damping_dissipation", "dashpot_dissipation", "energy_error")
STRESS = ("sxx", "syy", "sxy", "p", "q", "sxx_wall", "syy_wall")
TIME_SERIES = {"energy": ENERGY, "coordination": ("coordination",), "stress": STRESS, "unbalanced": ("unbalanced",)}
FORMATS = ("png", "svg", "pdf")


def refuse(path, key, why):
    print(f"clump2d: error: {path}: key '{key}': {why}", file=sys.stderr)
    sys.exit(2)


def read_summary(run_dir):
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            s = json.load(f)
            return s if isinstance(s, dict) else {}
    except (OSError, ValueError):
        return {}


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def read_run(run_dir):
    """Every row of series.csv as a dict (numbers as floats, nan where not a number; 'stage' kept)."""
    series = os.path.join(run_dir, "series.csv")
    if not os.path.isdir(run_dir):
        refuse(run_dir, "run_dir", "not a directory")
    if not os.path.exists(series) and os.path.exists(os.path.join(run_dir, "failure.json")):
        try:
            with open(os.path.join(run_dir, "failure.json")) as f:
                reason = json.load(f).get("reason", "numerical failure")
        except (OSError, ValueError, AttributeError):
            reason = "numerical failure"
        refuse(run_dir, "run_dir", f"the run failed and has no results ({reason})")
    if not os.path.isfile(series):
        refuse(series, "run_dir", "missing (not a run directory)")
    with open(series, newline="") as f:
        reader = csv.DictReader(f)
        columns = [c for c in (reader.fieldnames or []) if c != "stage"]
        rows = [{**{k: number(r.get(k)) for k in columns}, "stage": r.get("stage") or ""} for r in reader]
    return columns, rows


def finite(*values):
    return all(math.isfinite(v) for v in values)


def biaxial_rows(rows):
    """(shear, path): shear-stage rows sorted by eps_a, and consolidation + shear rows in order."""
    keys = ("eps_a", "eps_v", "sin_phi", "p", "q")
    shear = [r for r in rows if r["stage"] == "shear" and finite(*(r.get(k, math.nan) for k in keys))]
    path = [r for r in rows if r["stage"] in ("consolidate", "shear") and finite(r.get("p", math.nan), r.get("q", math.nan))]
    shear.sort(key=lambda v: v["eps_a"])
    return shear, path


def invalid_reasons(summary):
    """The reasons summary.json gives for "valid": false ([] for a valid run or no summary)."""
    return [] if summary.get("valid", True) is True else (summary.get("invalid_reasons") or ["invalid"])


def engine_name(summary):
    """As `clump2d compare` labels engines: summary "engine" (LIGGGHTS), "version" "yade ..." (YADE),
    else the native engine and its version."""
    if summary.get("engine"):
        return " ".join(str(summary["engine"]).split("(")[0].split()[:2])
    version = str(summary.get("version", ""))
    if version.lower().startswith("yade"):
        return "YADE " + version.split(None, 1)[1] if " " in version else "YADE"
    return "clump2d " + version if version else "clump2d"


def mixture_name(run_dir):
    """A mixture's entries and fractions from the run's assembly.csv header ("" when not a mixture)."""
    try:
        with open(os.path.join(run_dir, "assembly.csv")) as f:
            head = [line for line in (f.readline() for _ in range(64)) if line.startswith("#")]
    except OSError:
        return ""
    basis = next((m.group(1) for line in head if (m := re.search(r"mixture fraction_by=(\w+)", line))), None)
    if basis is None:
        return ""
    entries = []
    for line in head:
        m = re.match(r"# shape \d+ name=(\S+).*? fraction=([0-9.eE+-]+)", line)
        if m:
            entries.append(f"{m.group(1)} {100 * float(m.group(2)):g} %")
    return "mixture (" + ", ".join(entries) + f" by {basis})"


def series_name(summary, run_dir):
    """The shape series or mixture: assembly.csv, the grain type names (<shape>_<series>_...), the
    scene name; else None."""
    mixture = mixture_name(run_dir)
    if mixture:
        return mixture
    types = summary.get("grain_types", [])
    found = {t.split("_")[1] for t in types if isinstance(t, str) and t.count("_") >= 1} & set(SERIES)
    if len(found) == 1:
        return found.pop()
    if len(found) > 1:
        return "+".join(sorted(found))
    scene = str(summary.get("scene", os.path.basename(os.path.normpath(run_dir))))
    for s in SERIES:
        if s in scene.split("_") or scene.startswith(s):
            return s
    return None


def label(run_dir, summary, biaxial):
    """Legend entry: series or mixture, sigma3 (biaxial), engine, the run's directory and phi_max."""
    parts = [p for p in (series_name(summary, run_dir),) if p]
    s3 = summary.get("sigma0_Pa")
    if biaxial or s3 is not None:
        parts.append(f"σ3 = {s3 * MPA:g} MPa" if isinstance(s3, (int, float)) else "σ3 ?")
    parts.append(engine_name(summary))
    text = ", ".join(parts) + f" — {os.path.basename(os.path.normpath(run_dir))}"
    if biaxial and isinstance(summary.get("phi_max_deg"), (int, float)):
        text += f" (φ_max {summary['phi_max_deg']:.1f}°)"
    return text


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


def check_output_dir(out):
    """The figures' directory: absent (made), or a directory. Anything else (a file, a device, a
    pipe, a symbolic link, dangling or not) is refused, as the figure files are."""
    try:
        mode = os.lstat(out).st_mode
    except FileNotFoundError:
        return
    if not stat.S_ISDIR(mode):
        kind = next((name for test, name in ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISFIFO, "a named pipe"),
                                             (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                                             (stat.S_ISSOCK, "a socket")) if test(mode)), "a file")
        refuse(out, "--out", f"output directory is {kind}, not a directory")


def smoothed(values, n):
    """Centred moving average over n rows (n odd), shorter at the ends; nan rows stay gaps."""
    if n <= 1:
        return list(values)
    h, out = n // 2, []
    for i in range(len(values)):
        window = [v for v in values[max(0, i - h):i + h + 1] if math.isfinite(v)]
        out.append(sum(window) / len(window) if math.isfinite(values[i]) and window else math.nan)
    return out


# ---- panels: each draws into one axes ----

def style(k):
    return STYLES[k % len(STYLES)]


def colour(k):
    return plt.get_cmap("tab10")(k % 10)


def biaxial_panel(ax, name, data, opts):
    n = opts["smooth"]
    if name == "pq":
        for k, d in enumerate(data):
            path, shear = d["path"], d["shear"]
            p, q = smoothed([MPA * v["p"] for v in path], n), smoothed([MPA * v["q"] for v in path], n)
            start = next((i for i, v in enumerate(path) if v["stage"] == "shear"), len(path))
            ax.plot(p[:start + 1], q[:start + 1], "--", lw=0.8, color=colour(k))
            ax.plot(p[start:], q[start:], linestyle=style(k), lw=1.4, color=colour(k), label=d["label"])
            if start < len(path):
                ax.plot([p[start]], [q[start]], "^", ms=5, color=colour(k))
            peak = max(shear, key=lambda v: v["sin_phi"])
            ax.plot([0, 1.15 * MPA * peak["p"]], [0, 1.15 * MPA * peak["p"] * peak["sin_phi"]], ":", lw=0.9, color=colour(k))
            ax.plot([MPA * peak["p"]], [MPA * peak["q"]], "o", ms=3.5, color=colour(k))
        ax.plot([], [], ":", color="0.3", label=r"q = p sin φ_max (dotted), ● peak")
        ax.plot([], [], "--", lw=0.8, color="0.3", label="consolidation (dashed); ▲ shear start, shear stage solid")
        ax.set_xlabel(r"$p = (\sigma_1+\sigma_3)/2$ (MPa)")
        ax.set_ylabel(r"$q = (\sigma_1-\sigma_3)/2$ (MPa)")
        ax.set_xlim(left=0)
        return
    ylabel, y = {"sin_phi": (r"$\sin\phi_{mob} = (\sigma_1-\sigma_3)/(\sigma_1+\sigma_3)$", lambda v: v["sin_phi"]),
                 "eps_v": (r"$\varepsilon_v$ (%), dilation positive", lambda v: 100 * v["eps_v"]),
                 "q": (r"$q = (\sigma_1-\sigma_3)/2$ (MPa)", lambda v: MPA * v["q"])}[name]
    for k, d in enumerate(data):
        ax.plot([100 * v["eps_a"] for v in d["shear"]], smoothed([y(v) for v in d["shear"]], n), linestyle=style(k),
                lw=1.1, color=colour(k), label=d["label"])
    ax.set_xlabel(r"$\varepsilon_a$ (%), shear stage")
    ax.set_ylabel(ylabel)


QUANTITY = {"kinetic": "kinetic", "elastic": "elastic", "boundary_work": "boundary work", "gravity_work": "gravity work",
            "friction_dissipation": "friction dissipation", "viscous_dissipation": "viscous dissipation",
            "local_damping_dissipation": "local damping dissipation", "dashpot_dissipation": "dashpot dissipation",
            "energy_error": "ledger error", "sxx": "σxx", "syy": "σyy", "sxy": "σxy", "p": "p", "q": "q",
            "sxx_wall": "σxx (walls)", "syy_wall": "σyy (walls)"}


def time_panel(ax, name, data, opts):
    """Observables against time. One quantity: colour and style by run; several: colour by
    quantity, style by run."""
    columns = TIME_SERIES[name]
    scale = MPA if name == "stress" else 1.0
    drawn = 0
    for k, d in enumerate(data):
        rows = d["rows"]
        t = [r.get("time", math.nan) for r in rows]
        many = len(columns) > 1
        # Several quantities: those the run wrote and that are not 0 throughout (a ledger term of
        # an effect the scene does not have), and the ledger's error always.
        shown = [c for c in columns if c in d["columns"] and
                 (not many or c == "energy_error" or any(math.isfinite(r[c]) and r[c] != 0 for r in rows))]
        if not shown:
            ax.plot([], [], linestyle=style(k), color=colour(k), label=f"{d['label']} (series.csv has no {name} columns)")
        for j, c in enumerate(shown):
            v = smoothed([scale * r[c] for r in rows], opts["smooth"])
            if name == "unbalanced":
                v = [x if x > 0 else math.nan for x in v]  # log scale
            what = d["label"] if not many else (QUANTITY[c] if len(data) == 1 else f"{QUANTITY[c]}, {d['label']}")
            ax.plot(t, v, linestyle=style(k), lw=1.1, color=colour(ENERGY.index(c) if c in ENERGY else
                                                                      STRESS.index(c) if many else k), label=what)
            drawn += sum(1 for x in v if math.isfinite(x))
    stage_lines(ax, data[0]["rows"])
    ax.set_xlabel("time (s)")
    ax.set_ylabel({"energy": "energy (J/m)", "coordination": "coordination number (contacts per grain)",
                   "stress": "stress (MPa)", "unbalanced": "unbalanced force ratio"}[name])
    if name == "unbalanced" and drawn:
        ax.set_yscale("log")
    if not drawn:
        ax.text(0.5, 0.5, "no finite values", transform=ax.transAxes, ha="center", va="center", color="0.4")


def stage_lines(ax, rows):
    """A dotted line where the stage changes; each stage named at its start."""
    for k, b in enumerate(rows):
        if (k == 0 or b["stage"] != rows[k - 1]["stage"]) and b["stage"] and math.isfinite(b.get("time", math.nan)):
            if k > 0:
                ax.axvline(b["time"], color="0.5", lw=0.6, ls=":")
            ax.text(b["time"], 0.98, " " + b["stage"], transform=ax.get_xaxis_transform(), fontsize=6, color="0.4",
                    va="top", ha="left", rotation=90)


def draw_panel(ax, name, data, opts):
    (biaxial_panel if name in BIAXIAL else time_panel)(ax, name, data, opts)
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=6 if name in ("energy", "stress") else 7)
    if opts["smooth"] > 1:
        ax.text(0.99, 0.01, f"smoothed over {opts['smooth']} rows", transform=ax.transAxes, ha="right", va="bottom",
                fontsize=6, color="0.35")
    if opts["invalid"]:
        watermark(ax, "INVALID RESULT", "red")


def save(fig, out, stem, formats):
    paths = []
    for ext in formats:
        p = os.path.join(out, f"{stem}.{ext}")
        refuse_non_regular(p)
        fig.savefig(p, dpi=DPI, format=ext)
        paths.append(p)
    plt.close(fig)
    return paths


def parse(argv):
    o = {"runs": [], "out": None, "labels": [], "panels": None, "smooth": 1, "formats": ["png", "svg"]}
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in ("--out", "--label", "--panels", "--smooth", "--format"):
            if i + 1 >= len(argv):
                refuse(a, a, "needs a value")
            v = argv[i + 1]
            if a == "--out":
                o["out"] = v
            elif a == "--label":
                o["labels"].append(v)
            elif a == "--panels":
                o["panels"] = [p.strip() for p in v.split(",") if p.strip()]
                unknown = [p for p in o["panels"] if p not in BIAXIAL and p not in TIME_SERIES]
                if unknown or not o["panels"]:
                    refuse(v, "--panels", "unknown panel " + ", ".join(unknown) + "; panels: " +
                           ", ".join(BIAXIAL + tuple(TIME_SERIES)))
            elif a == "--smooth":
                if not re.fullmatch(r"[0-9]{1,6}", v) or int(v) % 2 == 0 or not 1 <= int(v) <= 10001:
                    refuse(v, "--smooth", "not an odd whole number of rows in 1 .. 10001")
                o["smooth"] = int(v)
            else:
                o["formats"] = [f.strip().lower() for f in v.split(",") if f.strip()]
                bad = [f for f in o["formats"] if f not in FORMATS]
                if bad or not o["formats"]:
                    refuse(v, "--format", "unknown format " + ", ".join(bad) + "; formats: " + ", ".join(FORMATS))
            i += 2
        else:
            o["runs"].append(a)
            i += 1
    if not o["runs"]:
        raise SystemExit(__doc__)
    if o["labels"] and len(o["labels"]) != len(o["runs"]):
        refuse(" ".join(o["labels"]), "--label", f"given {len(o['labels'])} times for {len(o['runs'])} runs (once per run, in order)")
    return o


def main(argv):
    o = parse(argv)
    out = o["out"] or o["runs"][0]
    data = []
    for k, r in enumerate(o["runs"]):
        summary = read_summary(r)
        columns, rows = read_run(r)
        shear, path = biaxial_rows(rows)
        data.append({"run": r, "summary": summary, "columns": columns, "rows": rows, "shear": shear, "path": path})
    biaxial = all(d["shear"] for d in data)
    panels = o["panels"] or (list(BIAXIAL) if biaxial else list(TIME_SERIES))
    for d in data:
        if not d["shear"] and any(p in BIAXIAL for p in panels):
            refuse(os.path.join(d["run"], "series.csv"), "--panels", "has no shear-stage rows (panels " +
                   ", ".join(p for p in panels if p in BIAXIAL) + " need a biaxial shear stage; the time-series panels: " +
                   ", ".join(TIME_SERIES) + ")")
    stems = panels + (["panels"] if len(panels) > 1 and o["panels"] else [])
    check_output_dir(out)
    for stem in stems:  # every output refused before anything is drawn
        for ext in o["formats"]:
            refuse_non_regular(os.path.join(out, f"{stem}.{ext}"))
    for k, d in enumerate(data):
        text = o["labels"][k] if o["labels"] else label(d["run"], d["summary"], biaxial)
        d["label"] = text + (" [INVALID]" if invalid_reasons(d["summary"]) else "")
        if invalid_reasons(d["summary"]):
            print(f"plot_run: WARNING: {d['run']} is not a valid result: {'; '.join(invalid_reasons(d['summary']))}",
                  file=sys.stderr)
        bad = {c: sum(1 for r in d["rows"] if not math.isfinite(r[c])) for c in d["columns"]}
        bad = {c: n for c, n in bad.items() if n}
        if bad:
            print(f"plot_run: WARNING: {d['run']}/series.csv has values that are not finite numbers, drawn as gaps: " +
                  ", ".join(f"{c} ({n} rows)" for c, n in sorted(bad.items())), file=sys.stderr)
    opts = {"smooth": o["smooth"], "invalid": any(invalid_reasons(d["summary"]) for d in data)}
    import_matplotlib()
    os.makedirs(out, exist_ok=True)
    written = []
    for name in panels:
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        draw_panel(ax, name, data, opts)
        fig.tight_layout()
        written += save(fig, out, name, o["formats"])
    if "panels" in stems:
        cols = 2
        rows = (len(panels) + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(6.4 * cols, 4.4 * rows), squeeze=False)
        for k, ax in enumerate(axes.ravel()):
            if k >= len(panels):
                ax.set_axis_off()
                continue
            draw_panel(ax, panels[k], data, opts)
            ax.text(-0.1, 1.02, f"({chr(ord('a') + k)})", transform=ax.transAxes, fontsize=11, weight="bold",
                    va="bottom")
        fig.tight_layout()
        written += save(fig, out, "panels", o["formats"])
    print("\n".join(written))


if __name__ == "__main__":
    main(sys.argv[1:])
