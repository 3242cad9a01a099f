"""The campaign's machine-readable results (issue 19), written by the report step:

  results.csv   one row per paper case (24): series, sigma3_mpa, mu, phi_max_deg, dilation_at_18,
                phi_residual_deg, paper_phi_max_deg, paper_dilation_at_18, role, circles_per_grain,
                outline_roundness, clump_roundness, cpu_s

role is "calibration" (the cases the configuration was chosen on, manifest "calibration_cases") or
"prediction"; the roundness columns are means over the series' grains (each grain counts with its
shape's value from the campaign's `shapes decompose` table, RESULTS/shapes/<series>.csv); cpu_s is
the case's own run (timing.json), the shared prep not included. An invalid or missing case has empty
result cells. Also: the previous configuration's results beside the new ones, the targets (goals,
not tests) and the campaign's cost.
"""
from __future__ import annotations

import csv
import json
from collections import Counter
from pathlib import Path

COLUMNS = ["series", "sigma3_mpa", "mu", "phi_max_deg", "dilation_at_18", "phi_residual_deg", "paper_phi_max_deg",
           "paper_dilation_at_18", "role", "circles_per_grain", "outline_roundness", "clump_roundness", "cpu_s"]


def paper_values(series_index: int, p: str, m: str, t2, t3, t4, t5):
    """(phi_max, dilation) of the paper for the case: Tables 2-3 at mu = 0.5, Tables 4-5 at 1 MPa."""
    if m == "0.5":
        return t2[p][series_index], t3[p][series_index]
    return t4[m][series_index], t5[m][series_index]


def grain_weighted_roundness(results: Path, series: str):
    """(outline, clump) mean Wadell roundness over the series' grains, or (None, None)."""
    table = results / "shapes" / f"{series}.csv"
    assembly = results / "assembly" / f"{series}.csv"
    if not table.exists():
        return None, None
    per_shape = {}
    with table.open() as f:
        for row in csv.DictReader(f):
            shape = Path(row["outline"]).stem.split("_")[0]
            per_shape[shape] = (float(row["outline_roundness"]), float(row["clump_roundness"]))
    counts = Counter()
    if assembly.exists():
        with assembly.open() as f:
            for row in csv.DictReader(line for line in f if not line.startswith("#")):
                counts[row["shape"]] += 1
    if not counts:  # no assembly: every shape once
        counts = Counter({k: 1 for k in per_shape})
    n = sum(c for k, c in counts.items() if k in per_shape)
    if n == 0:
        return None, None
    return (sum(per_shape[k][0] * c for k, c in counts.items() if k in per_shape) / n,
            sum(per_shape[k][1] * c for k, c in counts.items() if k in per_shape) / n)


def rows(res, results: Path, tables) -> list[dict]:
    t2, t3, t4, t5 = tables
    out = []
    series_names = ("high", "medium", "round")
    roundness = {s: grain_weighted_roundness(results, s) for s in series_names}
    for c in res.manifest["cases"]:
        if c.get("role") == "sensitivity" or c["damping"] != "chosen":
            continue
        s, p, m = c["series"], f"{c['sigma3_MPa']:g}", f"{c['mu']:g}"
        ref_phi, ref_dil = paper_values(series_names.index(s), p, m, t2, t3, t4, t5)
        summ = res.summary.get(c["name"])
        cpu = run_cpu(results / "runs" / c["name"] / "timing.json") if summ else None
        dil = summ.get("dilation_at_18") if summ else None
        out.append({
            "series": s, "sigma3_mpa": p, "mu": m,
            "phi_max_deg": summ.get("phi_max_deg") if summ else None,
            "dilation_at_18": 100 * dil if dil is not None else None,
            "phi_residual_deg": summ.get("phi_residual_deg") if summ else None,
            "paper_phi_max_deg": ref_phi, "paper_dilation_at_18": ref_dil,
            "role": c.get("role", "prediction"),
            "circles_per_grain": summ["elements"] / summ["grains"] if summ else None,
            "outline_roundness": roundness[s][0], "clump_roundness": roundness[s][1],
            "cpu_s": cpu, "case": c["name"], "invalid": c["name"] in res.invalid, "failed": c["name"] in res.failed,
        })
    return out


def write_csv(table: list[dict], path: Path) -> None:
    def cell(v):
        if v is None:
            return ""
        return f"{v:.6g}" if isinstance(v, float) else str(v)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in table:
            w.writerow([cell(r[k]) for k in COLUMNS])


def previous(path: Path) -> dict:
    """{(series, sigma3, mu): (phi_max, dilation)} of an earlier campaign's CSV (comment lines #); None
    where that campaign has no result (an empty cell: the case failed, was invalid or missing)."""
    if not path.exists():
        return {}

    def value(text):
        return float(text) if text.strip() else None

    with path.open() as f:
        return {(r["series"], r["sigma3_mpa"], r["mu"]): (value(r["phi_max_deg"]), value(r["dilation_at_18"]))
                for r in csv.DictReader(line for line in f if not line.startswith("#"))}


def targets(table: list[dict]) -> list[dict]:
    """The issue's goals for the predicted cases, each: goal, held (True/False/None), detail."""
    pred = [r for r in table if r["role"] == "prediction"]
    out = []

    def within(key, ref, tol):
        have = [r for r in pred if r[key] is not None]
        if not have:
            return None, "no values (missing or invalid runs, or the runs stop before 18 %)"
        bad = [f"{r['series']} {r['sigma3_mpa']} MPa μ={r['mu']}: {r[key]:.1f} vs {r[ref]:.1f}"
               for r in have if abs(r[key] - r[ref]) > tol]
        return (None if len(have) < len(pred) else not bad), (f"{len(have) - len(bad)} of {len(pred)} within; off: "
                                                             + "; ".join(bad) if bad else f"all {len(have)} within")
    held, detail = within("phi_max_deg", "paper_phi_max_deg", 3.0)
    out.append({"goal": "φ_max within 3° of Tables 2 and 4 (predicted cases)", "held": held, "detail": detail})
    held, detail = within("dilation_at_18", "paper_dilation_at_18", 1.5)
    out.append({"goal": "dilation at 18 % within 1.5 % of Tables 3 and 5 (predicted cases)", "held": held, "detail": detail})
    by = {(r["series"], r["sigma3_mpa"], r["mu"]): r["phi_max_deg"] for r in table}
    conds = sorted({(r["sigma3_mpa"], r["mu"]) for r in table})
    order_bad, gap_bad, missing = [], [], 0
    for p, m in conds:
        v = [by.get((s, p, m)) for s in ("high", "medium", "round")]
        if None in v:
            missing += 1
            continue
        if not v[0] > v[1] > v[2]:
            order_bad.append(f"{p} MPa μ={m}: {v[0]:.1f}/{v[1]:.1f}/{v[2]:.1f}")
        if m == "0.5" and v[0] - v[2] < 8.0:
            gap_bad.append(f"{p} MPa: {v[0] - v[2]:.1f}°")
    out.append({"goal": "strict order high > medium > round at every pressure and friction",
                "held": None if missing else not order_bad,
                "detail": "; ".join(order_bad) if order_bad else f"held at all {len(conds) - missing} conditions"})
    out.append({"goal": "high − round ≥ 8° at μ = 0.5 (every pressure)", "held": None if missing else not gap_bad,
                "detail": "; ".join(gap_bad) if gap_bad else "held"})
    return out


def run_cpu(timing: Path):
    """CPU s of a whole run, or None: no timing.json, or a resumed run's timing.json written before
    runs summed their processes (no "processes" key: it holds the last process only)."""
    if not timing.exists():
        return None
    t = json.loads(timing.read_text())
    if t.get("resumed") and "processes" not in t:
        return None
    return t.get("cpu_time_s")


def cost(res, results: Path) -> dict:
    """CPU seconds: per case (its run), per prep, and the whole campaign; `unknown` lists the runs
    whose CPU is not known (resumed before runs summed their processes), left out of the sums."""
    names = [c["name"] for c in res.manifest["cases"]] + [f"{s}_prep" for s in ("high", "medium", "round")]
    known = {n: run_cpu(results / "runs" / n / "timing.json") for n in names}
    unknown = [n for n in names if known[n] is None and (results / "runs" / n / "timing.json").exists()]
    cases = {c["name"]: known[c["name"]] or 0.0 for c in res.manifest["cases"]}
    preps = {f"{s}_prep": known[f"{s}_prep"] or 0.0 for s in ("high", "medium", "round")}
    return {"cases": cases, "preps": preps, "total_cpu_s": sum(cases.values()) + sum(preps.values()), "unknown": unknown}
