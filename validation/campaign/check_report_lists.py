#!/usr/bin/python3.11
"""The campaign report never lets a run that gave no result pass for one (ctest campaign_report_lists).

A results directory is made for the paper's manifest (cases/paper/manifest.json) with one valid run
(high_p1), one run stopped by a numerical guard (high_p2: failure.json, no summary) and one run
that finished invalid (high_p4: "valid": false); every other case is absent. report.py must:
  - name the stopped run as FAILED with its failure.json reason, and the invalid run as INVALID
    with its reasons, in the report's opening paragraph;
  - mark both in the per-case table, and leave their values empty in results.csv;
  - list neither as merely missing, and count only the valid run as present;
  - leave the CPU of a run resumed by a build that timed its last process only (timing.json
    without "processes") empty, and say the campaign's total is a lower bound;
  - read an earlier campaign's CSV (--previous) whose failed cases have empty cells.
Then combine_runs.py links a second results directory's re-run of high_p2 (a later stated rule)
over the first, and the report of the combination shows it while keeping high_p1 from the first.

  /usr/bin/python3.11 validation/campaign/check_report_lists.py --work DIR
"""
from __future__ import annotations

import argparse
import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
REASON = "overlap guard: element pair 12-40 overlaps 1.2 x the smaller radius"
INVALID = "stage consolidate hit its step cap"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--work", type=Path, required=True)
    w = ap.parse_args().work.resolve()
    shutil.rmtree(w, ignore_errors=True)
    for c in ("high_p1", "high_p2", "high_p4"):
        (w / "runs" / c).mkdir(parents=True)
    (w / "runs/high_p1/summary.json").write_text(json.dumps(
        {"valid": True, "grains": 1000, "elements": 25624, "sin_phi_max": 0.537, "phi_max_deg": 32.5,
         "dilation_at_18": 0.036, "phi_residual_deg": 24.8, "eps_a_final": 0.2, "eps_v_final": 0.03}))
    (w / "runs/high_p1/timing.json").write_text(json.dumps({"cpu_time_s": 108.0, "resumed": True}))
    (w / "runs/high_p2/failure.json").write_text(json.dumps({"reason": REASON}))
    previous = w / "previous.csv"
    previous.write_text("series,sigma3_mpa,mu,phi_max_deg,dilation_at_18\nhigh,1,0.5,30.0,3.0\nhigh,2,0.5,,\n")
    (w / "runs/high_p4/summary.json").write_text(json.dumps({"valid": False, "invalid_reasons": [INVALID]}))
    r = subprocess.run([sys.executable, str(HERE / "report.py"), str(w), "--cases", str(REPO / "cases" / "paper"),
                        "--out", str(w / "report"), "--results-csv", str(w / "results.csv"),
                        "--previous", str(previous)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout + r.stderr)
        print("check_report_lists: report.py failed (exit %d)" % r.returncode)
        return 1
    md = (w / "report" / "report.md").read_text()
    intro = next(line for line in md.splitlines() if line.startswith("Results in"))
    rows = {(x["series"], x["sigma3_mpa"], x["mu"]): x for x in csv.DictReader((w / "results.csv").open())}
    table = {}  # the per-case table's row of each case (its first row; the previous campaign's table follows)
    for line in md.splitlines():
        if line.startswith("| high "):
            table.setdefault(line.split("|")[1].strip(), line)
    missing = intro.split("missing: ", 1)[1].split(")", 1)[0].split(", ") if "missing: " in intro else []
    checks = {
        "failed_named_with_reason": "1 run(s) FAILED" in intro and "high_p2: " + REASON in intro,
        "invalid_named_with_reason": "1 run(s) INVALID" in intro and "high_p4: " + INVALID in intro,
        "present_count_is_valid_runs_only": intro.startswith("Results in `%s`. 1 of " % w),
        "neither_listed_as_missing": "high_p2" not in missing and "high_p4" not in missing and "high_p0.1" in missing,
        "table_marks_failed": "(FAILED)" in table.get("high 2 MPa μ=0.5", ""),
        "table_marks_invalid": "(INVALID)" in table.get("high 4 MPa μ=0.5", ""),
        "csv_empty_for_both": all(rows[("high", p, "0.5")]["phi_max_deg"] == "" and
                                  rows[("high", p, "0.5")]["dilation_at_18"] == "" for p in ("2", "4")),
        "csv_has_the_valid_run": rows[("high", "1", "0.5")]["phi_max_deg"] == "32.5",
        "cpu_of_old_resumed_run_empty": rows[("high", "1", "0.5")]["cpu_s"] == "",
        "total_cpu_said_lower_bound": "lower bound: high_p1" in md,
        "previous_with_empty_cells_read": "| high 1 MPa μ=0.5 | 30.0 | 32.5 |" in md,
    }
    # A later rule re-runs high_p2 into another directory; the combination takes it from there.
    over = w / "override"
    (over / "runs" / "high_p2").mkdir(parents=True)
    (over / "runs/high_p2/summary.json").write_text(json.dumps(
        {"valid": True, "grains": 1000, "elements": 25624, "phi_max_deg": 32.2, "dilation_at_18": 0.034,
         "phi_residual_deg": 24.9, "eps_a_final": 0.2, "eps_v_final": 0.03}))
    comb = w / "combined"
    r2 = subprocess.run([sys.executable, str(HERE / "combine_runs.py"), str(comb), "--base", str(w), "--override", str(over),
                         "--cases", str(REPO / "cases" / "paper")], capture_output=True, text=True)
    r3 = subprocess.run([sys.executable, str(HERE / "report.py"), str(comb), "--cases", str(REPO / "cases" / "paper"),
                         "--out", str(comb / "report"), "--results-csv", str(comb / "results.csv")],
                        capture_output=True, text=True)
    if r2.returncode != 0 or r3.returncode != 0:
        print(r2.stdout + r2.stderr + r3.stdout + r3.stderr)
        checks["combined_report_ran"] = False
    else:
        crow = {(x["series"], x["sigma3_mpa"], x["mu"]): x for x in csv.DictReader((comb / "results.csv").open())}
        checks["combined_takes_the_rerun"] = crow[("high", "2", "0.5")]["phi_max_deg"] == "32.2"
        checks["combined_keeps_the_base"] = crow[("high", "1", "0.5")]["phi_max_deg"] == "32.5"
        checks["combined_keeps_invalid"] = crow[("high", "4", "0.5")]["phi_max_deg"] == ""
    for k, ok in checks.items():
        print("%-34s %s" % (k, "ok" if ok else "FAILED"))
    print("check_report_lists: %s" % ("PASS" if all(checks.values()) else "FAIL"))
    return 0 if all(checks.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
