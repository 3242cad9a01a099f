#!/usr/bin/python3.11
"""The campaign report (the workflow's last rule): Tables 2-5 re-measured beside the paper's
values, Figures 7-14 re-made as PNG, the paper's trend checks marked held / not held, the three
assemblies, the damping-sensitivity comparison. Markdown + HTML + JSON.

  /usr/bin/python3.11 validation/campaign/report.py RESULTS_DIR [--cases DIR] [--out RESULTS_DIR/report]

RESULTS_DIR is the workflow's `results` (runs/<case>/summary.json and
series.csv, assembly/<series>.svg, compare/...); --cases the scene directory with manifest.json
(cases/paper, or RESULTS_DIR/cases when the workflow generated them). Nothing here is tuned to the paper's numbers: the
differences are printed as measured.
"""
from __future__ import annotations

import argparse
import csv
import html
import json
import math
import os
import shutil
import stat
import sys
from pathlib import Path

import matplotlib

import results_table  # noqa: E402  (validation/campaign/results_table.py, beside this file)

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SERIES = ("high", "medium", "round")
SERIES_NAME = {"high": "High angular", "medium": "Medium angular", "round": "Round"}
PRESSURES = ("0.1", "0.5", "1", "2", "4")
FRICTIONS = ("0", "0.25", "0.5", "0.75")
# The seed paper's Tables 2-5 (phi_max in degrees, dilation at eps_a = 18 % in %).
PAPER_T2 = {"0.1": (41.8, 39.7, 30.3), "0.5": (42.1, 38.0, 30.8), "1": (41.5, 36.8, 30.4), "2": (41.0, 35.8, 28.4),
            "4": (40.5, 36.4, 27.1)}
PAPER_T3 = {"0.1": (7.4, 6.6, 3.4), "0.5": (7.1, 6.8, 4.1), "1": (6.2, 5.5, 3.9), "2": (6.1, 5.1, 2.5),
            "4": (5.4, 3.6, 2.4)}
PAPER_T4 = {"0": (18.3, 14.3, 12.9), "0.25": (34.6, 30.2, 25.2), "0.5": (41.5, 36.8, 30.4), "0.75": (44.0, 38.7, 33.2)}
PAPER_T5 = {"0": (1.0, 0.5, 0.6), "0.25": (3.3, 2.0, 0.7), "0.5": (6.2, 5.5, 3.9), "0.75": (8.8, 6.3, 5.3)}


def case_name(series: str, kind: str, value: str) -> str:
    if kind == "mu" and value == "0.5":
        return f"{series}_p1"  # the paper's Tables 2 and 4 share this test
    return f"{series}_{kind}{value}"


class ReportInputError(Exception):
    """A results file that cannot be read as a result (exit 2, naming the file and the key)."""


class Results:
    def __init__(self, root: Path, cases: Path | None = None):
        self.root = root
        self.manifest = json.loads(((cases or root / "cases") / "manifest.json").read_text())
        self.summary: dict[str, dict] = {}
        self.invalid: dict[str, list] = {}  # cases whose summary says "valid": false, with the reasons
        self.failed: dict[str, str] = {}  # cases stopped by a numerical guard (failure.json), with the reason
        for c in self.manifest["cases"]:
            p = root / "runs" / c["name"] / "summary.json"
            if p.exists():
                s = json.loads(p.read_text())
                # Only JSON true is a result: "false" (a string), a missing key or null would read as
                # valid by truth value, and an invalid run would enter the tables.
                if not isinstance(s.get("valid"), bool):
                    raise ReportInputError(f"{p}: key 'valid' must be true or false (a JSON boolean), not "
                                           f"{json.dumps(s['valid']) if 'valid' in s else 'missing'}")
                if s["valid"]:
                    self.summary[c["name"]] = s
                else:
                    # Never a result: not in the tables, figures or trend checks; listed with why.
                    self.invalid[c["name"]] = s.get("invalid_reasons") or ["invalid"]
            elif (f := root / "runs" / c["name"] / "failure.json").exists():
                # Stopped by a numerical guard (exit 3): no summary, never a result; listed with why.
                self.failed[c["name"]] = json.loads(f.read_text()).get("reason", "numerical failure")

    def phi_max(self, case: str):
        s = self.summary.get(case)
        return None if s is None or "phi_max_deg" not in s else s["phi_max_deg"]

    def dilation(self, case: str):
        """(eps_v in %, eps_a where measured): at 18 % when reached, else at the final strain."""
        s = self.summary.get(case)
        if s is None:
            return None, None
        if s.get("dilation_at_18") is not None:
            return 100 * s["dilation_at_18"], 0.18
        if "eps_v_final" in s:
            return 100 * s["eps_v_final"], s.get("eps_a_final")
        return None, None

    def shear(self, case: str):
        xs, ss, vs = [], [], []
        p = self.root / "runs" / case / "series.csv"
        if not p.exists():
            return xs, ss, vs
        with p.open() as f:
            for r in csv.DictReader(f):
                if r["stage"] != "shear":
                    continue
                try:
                    x, s, v = float(r["eps_a"]), float(r["sin_phi"]), float(r["eps_v"])
                except ValueError:
                    continue
                if all(math.isfinite(t) for t in (x, s, v)):
                    xs.append(x), ss.append(s), vs.append(v)
        return xs, ss, vs


def fmt(x, f="{:.1f}"):
    return "–" if x is None else f.format(x)


def table_rows(res: Results, kind: str, values, paper: dict, quantity: str):
    """Rows: condition, then per series ours | paper | diff."""
    rows = []
    strains = set()
    for v in values:
        row = [v]
        for i, s in enumerate(SERIES):
            case = case_name(s, kind, v)
            if quantity == "phi":
                ours = res.phi_max(case)
            else:
                ours, at = res.dilation(case)
                if at is not None:
                    strains.add(round(at, 4))
            ref = paper[v][i]
            row += [fmt(ours), fmt(ref), fmt(None if ours is None else ours - ref, "{:+.1f}")]
        rows.append(row)
    return rows, strains


def monotone(values, increasing: bool):
    """(held strictly at every step, held from the first to the last value, violations)."""
    vals = [v for v in values if v is not None]
    if len(vals) < len(values) or len(vals) < 2:
        return None, None, []
    steps = [(b - a) for a, b in zip(vals, vals[1:])]
    bad = [i for i, d in enumerate(steps) if (d <= 0 if increasing else d >= 0)]
    overall = (vals[-1] > vals[0]) if increasing else (vals[-1] < vals[0])
    return not bad, overall, bad


def mark(ok):
    return "n/a (runs missing)" if ok is None else ("held" if ok else "**not held**")


def trend_checks(res: Results):
    checks = []
    # Angularity up -> phi_max up and dilation up, at every pressure and friction.
    for kind, values in (("p", PRESSURES), ("mu", FRICTIONS)):
        for v in values:
            cases = [case_name(s, kind, v) for s in reversed(SERIES)]  # round, medium, high
            phis = [res.phi_max(c) for c in cases]
            dils = [res.dilation(c)[0] for c in cases]
            label = f"σ3 = {v} MPa" if kind == "p" else f"μ = {v}"
            pt = PAPER_T2 if kind == "p" else PAPER_T4
            pd = PAPER_T3 if kind == "p" else PAPER_T5
            checks.append({"trend": f"angularity ↑ → φ_max ↑ ({label})", "ours": monotone(phis, True)[0],
                           "paper": monotone(list(reversed(pt[v])), True)[0],
                           "values": "round/medium/high " + "/".join(fmt(x) for x in phis) + "°"})
            checks.append({"trend": f"angularity ↑ → dilation ↑ ({label})", "ours": monotone(dils, True)[0],
                           "paper": monotone(list(reversed(pd[v])), True)[0],
                           "values": "round/medium/high " + "/".join(fmt(x, "{:.2f}") for x in dils) + " %"})
    for i, s in enumerate(SERIES):
        phis = [res.phi_max(case_name(s, "p", p)) for p in PRESSURES]
        strict, overall, _ = monotone(phis, False)
        checks.append({"trend": f"σ3 ↑ → φ_max ↓ ({SERIES_NAME[s]}, every step 0.1→4 MPa)", "ours": strict,
                       "paper": monotone([PAPER_T2[p][i] for p in PRESSURES], False)[0],
                       "values": "/".join(fmt(x) for x in phis) + "°"})
        checks.append({"trend": f"σ3 ↑ → φ_max ↓ ({SERIES_NAME[s]}, 0.1 MPa vs 4 MPa)", "ours": overall,
                       "paper": monotone([PAPER_T2[p][i] for p in PRESSURES], False)[1],
                       "values": f"{fmt(phis[0])}° → {fmt(phis[-1])}°"})
        phis = [res.phi_max(case_name(s, "mu", m)) for m in FRICTIONS]
        checks.append({"trend": f"μ ↑ → φ_max ↑ ({SERIES_NAME[s]})", "ours": monotone(phis, True)[0],
                       "paper": monotone([PAPER_T4[m][i] for m in FRICTIONS], True)[0],
                       "values": "/".join(fmt(x) for x in phis) + "°"})
    return checks


def engine_name(summary: dict) -> str:
    """The engine that wrote a run, as `clump2d compare` labels it: "engine" (LIGGGHTS), "version"
    "yade ..." (YADE), else the native clump2d and its version."""
    if summary.get("engine"):
        return " ".join(str(summary["engine"]).split("(")[0].split()[:2])
    version = str(summary.get("version", ""))
    if version.lower().startswith("yade"):
        return "YADE " + version.split(None, 1)[-1]
    return f"clump2d {version}".strip()


def figures(res: Results, out: Path):
    """Figures 7-14 as PNG (300 dpi) + SVG. Every curve is labelled with its series, σ3, μ and engine;
    the paper's values for the same case are overlaid (sin φ figures: sin φ_max of Tables 2/4 as a
    dashed line; ε_v figures: the dilation at ε_a = 18 % of Tables 3/5, a diamond at 18 % or, when the
    runs stop earlier, dashes at the right edge), so the difference is read off the figure itself."""
    plt.rcParams["svg.fonttype"] = "none"  # SVG text stays text (searchable, editable)
    tiny = res.manifest.get("tiny", False)
    count = res.manifest.get("count", 40 if tiny else 1000)
    mark_text = "TINY" if tiny else ("SMALL" if count != 1000 else "")
    made = []
    # (series, kind, value): the case and where its paper values are (kind p: Tables 2/3, mu: 4/5).
    specs = [
        (7, 8, "High angular grains, different confining pressures", [("high", "p", p) for p in PRESSURES]),
        (9, 10, "Three series, σ3 = 1 MPa", [(s, "p", "1") for s in SERIES]),
        (11, 12, "High angular grains, different friction coefficients", [("high", "mu", m) for m in FRICTIONS]),
        (13, 14, "Three series, μ = 0.75", [(s, "mu", "0.75") for s in SERIES]),
    ]
    for fs, fv, title, curves in specs:
        for num, q, ylabel in ((fs, 1, r"$\sin\phi_{mob}$"), (fv, 2, r"$\varepsilon_v$ (%), dilation positive")):
            fig, ax = plt.subplots(figsize=(6.4, 4.4))
            xmax, overlays = 0.0, []
            for k, (series, kind, value) in enumerate(curves):
                case = case_name(series, kind, value)
                xs, ss, vs = res.shear(case)
                if not xs:
                    continue
                colour = plt.get_cmap("tab10")(k % 10)
                summ = res.summary.get(case, {})
                s3 = summ.get("sigma0_Pa")
                s3_text = f"{s3 * 1e-6:g}" if s3 is not None else (value if kind == "p" else "1")
                mu = value if kind == "mu" else "0.5"
                ys = ss if q == 1 else [100 * v for v in vs]
                ax.plot([100 * x for x in xs], ys, lw=1.2, color=colour,
                        label=f"{SERIES_NAME[series]}, σ3 = {s3_text} MPa, μ = {mu} ({engine_name(summ)})")
                xmax = max(xmax, 100 * max(xs))
                i = SERIES.index(series)
                if q == 1:
                    phi = (PAPER_T2 if kind == "p" else PAPER_T4)[value][i]
                    overlays.append((colour, math.sin(math.radians(phi))))
                else:
                    overlays.append((colour, (PAPER_T3 if kind == "p" else PAPER_T5)[value][i]))
            table = {"p": ("2", "3"), "mu": ("4", "5")}[curves[0][1]][q - 1]
            if q == 1:
                for colour, y in overlays:
                    ax.axhline(y, ls="--", lw=0.9, color=colour, alpha=0.8)
                if overlays:
                    ax.plot([], [], "--", color="0.3", lw=0.9, label=f"paper (Table {table}): sin φ_max, dashed")
            elif xmax >= 18.0:
                for colour, y in overlays:
                    ax.plot([18.0], [y], "D", ms=5, color=colour, mec="k", mew=0.5)
                if overlays:
                    ax.plot([], [], "D", color="0.3", ms=5, label=f"paper (Table {table}): ε_v at ε_a = 18 %")
            else:
                # The runs stop before 18 %: the paper's value as dashes at the right edge, labelled so.
                for colour, y in overlays:
                    ax.axhline(y, xmin=0.85, xmax=1.0, ls="--", lw=1.4, color=colour)
                if overlays:
                    ax.plot([], [], "--", color="0.3", lw=1.4,
                            label=f"paper (Table {table}): ε_v at ε_a = 18 % (right edge; runs end at {xmax:.3g} %)")
            ax.set_xlabel(r"$\varepsilon_a$ (%)")
            ax.set_ylabel(ylabel)
            ax.set_title(f"Figure {num}: {title}", fontsize=10)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7)
            if mark_text:
                # Not the paper's 1000-grain test: the figure must say so wherever it is copied to.
                ax.text(0.5, 0.5, mark_text, transform=ax.transAxes, ha="center", va="center", fontsize=60,
                        color="tab:orange", alpha=0.25, rotation=25, weight="bold", zorder=0)
            fig.tight_layout()
            name = f"figure_{num:02d}.png"
            fig.savefig(out / name, dpi=300)
            fig.savefig(out / f"figure_{num:02d}.svg")
            plt.close(fig)
            made.append((num, name, title, "sin φ_mob" if q == 1 else "ε_v"))
    return made


def md_table(header, rows):
    s = "| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n"
    for r in rows:
        s += "| " + " | ".join(str(c) for c in r) + " |\n"
    return s


def html_table(header, rows):
    s = "<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>\n"
    for r in rows:
        s += "<tr>" + "".join(f"<td>{html.escape(str(c)).replace('**', '')}</td>" for c in r) + "</tr>\n"
    return s + "</table>\n"


def refuse_non_regular_outputs(out, results_csv):
    """Why the report may not be written, or "": savefig and write_text write through whatever the
    name is, so an output named like the report's (report.*, results.csv, figure_*) that is a
    device, pipe, socket, directory or symbolic link is refused before anything is written
    (docs/exit-codes.md: an output replaces only a regular file)."""
    names = []
    if out.exists() or out.is_symlink():
        if not out.is_dir():
            return f"{out}: key '--out': not a directory"
        names = [p for p in out.iterdir() if p.name.startswith(("report.", "results.csv", "figure_"))]
    if results_csv is not None:
        names.append(Path(results_csv))
    for p in names:
        try:
            mode = os.lstat(p).st_mode
        except FileNotFoundError:
            continue
        if not stat.S_ISREG(mode):
            kind = ("a symbolic link" if stat.S_ISLNK(mode) else "a character device" if stat.S_ISCHR(mode) else
                    "a block device" if stat.S_ISBLK(mode) else "a named pipe" if stat.S_ISFIFO(mode) else
                    "a socket" if stat.S_ISSOCK(mode) else "a directory" if stat.S_ISDIR(mode) else "not a regular file")
            return f"{p}: key '--out': output is {kind}: an output replaces only a regular file"
    return ""


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("results", type=Path)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--cases", type=Path, help="directory with manifest.json (default RESULTS_DIR/cases)")
    ap.add_argument("--results-csv", type=Path, help="also write results.csv here (the workflow: cases/paper/results.csv)")
    ap.add_argument("--previous", type=Path, help="an earlier campaign's results (CSV) to show beside this one")
    a = ap.parse_args(argv[1:])
    out = a.out or a.results / "report"
    try:
        res = Results(a.results, a.cases)
    except ReportInputError as e:
        print(f"report.py: error: {e}", file=sys.stderr)
        return 2  # nothing written
    refusal = refuse_non_regular_outputs(out, a.results_csv)
    if refusal:
        print(f"report.py: error: {refusal}", file=sys.stderr)
        return 2  # nothing written
    out.mkdir(parents=True, exist_ok=True)
    tiny = res.manifest.get("tiny", False)
    count = res.manifest.get("count", 40 if tiny else 1000)
    small = tiny or count != 1000 or res.manifest.get("shear_strain", 0.2) < 0.18
    blocks = []  # ("h"/"p"/"table"/"img", ...)

    blocks.append(("h1", "clump2d: the seed paper's campaign re-measured"))
    missing = [c["name"] for c in res.manifest["cases"]
               if c["name"] not in res.summary and c["name"] not in res.invalid and c["name"] not in res.failed]
    intro = (f"Results in `{a.results}`. {len(res.summary)} of {len(res.manifest['cases'])} runs present"
             + (f" (missing: {', '.join(missing)})" if missing else "") + ". "
             "Shear stage only; φ_max = asin(max sin φ_mob); dilation = ε_v at ε_a = 18 % (Tables 3, 5). "
             "Periodic cell (the paper used a circular specimen; see below). Parameters are Table 1's, "
             "damping and rates as cases/paper/README.md states" +
             (f", with one stated deviation: friction {res.manifest['prep_mu']:g} in stages 1-2 (compaction, "
              "equilibrium), for the dense start the paper's dilation shows (Table 1's mu = 0.5 there left "
              "the assemblies at critical density; cases/paper/README.md, \"Friction in stages 1-2\")"
              if res.manifest.get("prep_mu") is not None else "; Table 1's friction in every stage") +
             ". Nothing is fitted to the paper's values.")
    if res.failed:
        intro += (f" **{len(res.failed)} run(s) FAILED** (stopped by a numerical guard, exit 3; no result): " +
                  "; ".join(f"{name}: {r}" for name, r in sorted(res.failed.items())) + ".")
    if res.invalid:
        intro += (f" **{len(res.invalid)} run(s) INVALID** (a stage did not end on its criterion; left out of every "
                  "table, figure and trend check): " +
                  "; ".join(f"{name}: {' / '.join(r)}" for name, r in sorted(res.invalid.items())) + ".")
    if small:
        intro += (f" **{'TINY' if tiny else 'SMALL'} configuration: {count} grains, "
                  f"{100 * res.manifest.get('shear_strain', 0.2):g} % axial strain — the numbers are not comparable "
                  "with the paper's 1000-grain tests" + ("; dilation is taken at the final strain" if
                                                         res.manifest.get("shear_strain", 0.2) < 0.18 else "") + ".**")
    blocks.append(("p", intro))

    tabs = {}
    for num, kind, values, paper, q, title in (
            (2, "p", PRESSURES, PAPER_T2, "phi", "Table 2: φ_max (°) at different confining pressures (μ = 0.5)"),
            (3, "p", PRESSURES, PAPER_T3, "dil", "Table 3: dilation (%) at ε_a = 18 %, different confining pressures"),
            (4, "mu", FRICTIONS, PAPER_T4, "phi", "Table 4: φ_max (°) at different friction coefficients (σ3 = 1 MPa)"),
            (5, "mu", FRICTIONS, PAPER_T5, "dil", "Table 5: dilation (%) at ε_a = 18 %, different friction coefficients")):
        rows, strains = table_rows(res, kind, values, paper, q)
        head = ["σ3 (MPa)" if kind == "p" else "μ"]
        for s in SERIES:
            head += [f"{SERIES_NAME[s]}: ours", "paper", "Δ"]
        blocks.append(("h2", title))
        if q == "dil" and strains and strains != {0.18}:
            blocks.append(("p", "Dilation measured at ε_a = " + ", ".join(f"{100 * x:g} %" for x in sorted(strains))
                           + " (the runs stop before 18 %)."))
        blocks.append(("table", head, rows))
        tabs[num] = {"header": head, "rows": rows}

    # The configuration, which cases chose it, and the machine-readable table (issue 19).
    table = results_table.rows(res, a.results, (PAPER_T2, PAPER_T3, PAPER_T4, PAPER_T5))
    results_table.write_csv(table, out / "results.csv")
    if a.results_csv:
        results_table.write_csv(table, a.results_csv)
    cfg = res.manifest.get("configuration", {})
    cal = res.manifest.get("calibration_cases", [])
    blocks.append(("h2", "Configuration, calibration and predictions"))
    blocks.append(("p", f"Configuration `{cfg.get('name', '?')}`: outlines `{cfg.get('library', 'cases/shapes')}`, "
                   f"decomposition `{cfg.get('decomposition', 'greedy')}` (fidelity {cfg.get('fidelity', 0.02)}, "
                   f"min_radius {cfg.get('min_radius', 0.03)}), friction {cfg.get('prep_mu')} in stages 1-2. "
                   f"Calibration set: {', '.join(cal) or '(none)'}; cases/paper/README.md (\"The configuration and "
                   "how it was chosen\") states the rule and whether any parameter was adjusted to these cases. "
                   "Every other case is a prediction. `results.csv` holds one row per case with its role."))
    rows = [[f"{r['series']} {r['sigma3_mpa']} MPa μ={r['mu']}", r["role"] + (" (INVALID)" if r["invalid"] else " (FAILED)" if r.get("failed") else ""),
             fmt(r["phi_max_deg"]), fmt(r["paper_phi_max_deg"]), fmt(r["dilation_at_18"]), fmt(r["paper_dilation_at_18"]),
             fmt(r["circles_per_grain"]), fmt(r["outline_roundness"], "{:.3f}"), fmt(r["clump_roundness"], "{:.3f}"),
             fmt(r["cpu_s"], "{:.0f}")] for r in table]
    blocks.append(("table", ["case", "role", "φ_max (°)", "paper", "dilation at 18 % (%)", "paper", "circles a grain",
                             "outline roundness", "clump roundness", "CPU s"], rows))
    goals = results_table.targets(table)
    blocks.append(("h2", "Targets (goals of the predicted cases, not tests)"))
    blocks.append(("table", ["goal", "held", "detail"], [[g["goal"], mark(g["held"]), g["detail"]] for g in goals]))
    prev = results_table.previous(a.previous) if a.previous else {}
    if prev:
        blocks.append(("h2", f"The previous configuration beside this one ({a.previous.name})"))
        rows = []
        for r in table:
            key = (r["series"], r["sigma3_mpa"], r["mu"])
            if key in prev:
                rows.append([f"{r['series']} {r['sigma3_mpa']} MPa μ={r['mu']}", fmt(prev[key][0]), fmt(r["phi_max_deg"]),
                             fmt(r["paper_phi_max_deg"]), fmt(prev[key][1]), fmt(r["dilation_at_18"]),
                             fmt(r["paper_dilation_at_18"])])
        blocks.append(("table", ["case", "φ_max previous", "now", "paper", "dilation previous", "now", "paper"], rows))
    spend = results_table.cost(res, a.results)
    blocks.append(("p", f"Cost: {spend['total_cpu_s'] / 3600:.2f} CPU-hours for the whole campaign (the runs "
                   f"{sum(spend['cases'].values()) / 3600:.2f} h, the three preps "
                   f"{sum(spend['preps'].values()) / 60:.1f} min); per case in the table above." +
                   (f" Not counted, so the total is a lower bound: {', '.join(spend['unknown'])} (resumed by a build "
                    "whose timing.json held the last process only; their CPU is left empty)." if spend["unknown"] else "")))

    blocks.append(("h2", "Trend checks (paper section 6)"))
    checks = trend_checks(res)
    rows = [[c["trend"], mark(c["ours"]), c["values"], mark(c["paper"])] for c in checks]
    blocks.append(("table", ["trend", "ours", "our values", "paper's own tables"], rows))
    held = sum(1 for c in checks if c["ours"])
    blocks.append(("p", f"{held} of {len(checks)} checks held in our runs. 'Every step' asks for a strict decrease at "
                   "each pressure step; the paper's own Table 2 does not meet it for the high and medium series."))

    blocks.append(("h2", "Figures 7–14 (re-made)"))
    for num, name, title, q in figures(res, out):
        blocks.append(("img", name, f"Figure {num}: {q} against ε_a — {title}"))

    blocks.append(("h2", "Assemblies (paper Figure 6)"))
    for s in SERIES:
        svg = a.results / "assembly" / f"{s}.svg"
        if svg.exists():
            shutil.copyfile(svg, out / f"assembly_{s}.svg")
            blocks.append(("img", f"assembly_{s}.svg", f"{SERIES_NAME[s]} assembly"))

    blocks.append(("h2", "Damping interpretation: sensitivity"))
    dj = a.results / "compare" / "damping" / "compare.json"
    if dj.exists():
        d = json.loads(dj.read_text())
        p = d["pairs"][0]
        ec = (a.results / "compare" / "damping" / "exit_code")
        verdict = {"pass": "not sensitive within the tolerance", "fail": "**sensitive beyond the tolerance**"}.get(
            p["verdict"], p["verdict"])
        blocks.append(("p", "high_p1 with the chosen reading (α = 5 s⁻¹ global + ζ = 0.01 contact) against the other "
                       "reading (α = 0.01 s⁻¹ + ζ = 0.05), `validation/campaign/damping_tolerance.toml`: "
                       f"{verdict} (compare exit {ec.read_text().strip() if ec.exists() else '?'})."))
        blocks.append(("table", ["Δ peak φ (°)", "Δ ε_a at peak", "RMS Δ sin φ", "Δ dilation", "at ε_a", "Δ residual φ (°)"],
                       [[fmt(p.get("d_phi_max_deg"), "{:+.2f}"), fmt(p.get("d_eps_a_at_peak"), "{:+.4f}"),
                         fmt(p.get("rms_d_sin_phi"), "{:.4f}"), fmt(p.get("d_dilation"), "{:+.4f}"),
                         fmt(p.get("dilation_strain"), "{:.3f}"), fmt(p.get("d_phi_residual_deg"), "{:+.2f}")]]))
    else:
        blocks.append(("p", "Not run."))
    blocks.append(("h2", "Per-condition comparisons"))
    blocks.append(("p", "High/medium/round at each condition: " + ", ".join(
        f"[{c}](../compare/{c}/compare.md)" for c in [f"p{p}" for p in PRESSURES] + ["mu0", "mu0.25", "mu0.75"]) + "."))
    blocks.append(("h2", "Boundary"))
    blocks.append(("p", "Every run here is a periodic cell. The paper's circular specimen (outer layer driven by "
                   "the strain-rate field, interior Love stress) is `biaxial_protocol boundary = \"circular\"`; "
                   "one pressure of it beside the periodic cell (400 grains) is in cases/paper/README.md, "
                   "\"Boundary\". The whole 1000-grain campaign at fidelity 0.02 is about 2.5 CPU-hours; a tiny "
                   "report is what CI makes."))

    md, body = "", ""
    for b in blocks:
        if b[0] == "h1":
            md += f"# {b[1]}\n\n"
            body += f"<h1>{html.escape(b[1])}</h1>\n"
        elif b[0] == "h2":
            md += f"## {b[1]}\n\n"
            body += f"<h2>{html.escape(b[1])}</h2>\n"
        elif b[0] == "p":
            md += b[1] + "\n\n"
            body += f"<p>{html.escape(b[1]).replace('**', '')}</p>\n"
        elif b[0] == "table":
            md += md_table(b[1], b[2]) + "\n"
            body += html_table(b[1], b[2])
        elif b[0] == "img":
            md += f"![{b[2]}]({b[1]})\n\n"
            body += f'<figure><img src="{html.escape(b[1])}" width="560"><figcaption>{html.escape(b[2])}</figcaption></figure>\n'
    (out / "report.md").write_text(md)
    (out / "report.html").write_text("<!DOCTYPE html><html><head><meta charset='utf-8'><title>clump2d campaign</title>"
                                     "<style>table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px}"
                                     "</style></head><body>\n" + body + "</body></html>\n")
    (out / "report.json").write_text(json.dumps({"tables": tabs, "trends": checks, "missing": missing, "tiny": tiny,
                                                 "targets": goals, "cost": spend, "invalid": res.invalid, "failed": res.failed},
                                                indent=2, ensure_ascii=False) + "\n")
    print(f"report.py: {out / 'report.md'} ({len(res.summary)} runs, {held}/{len(checks)} trend checks held)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
