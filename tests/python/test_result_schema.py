#!/usr/bin/python3.11
"""The result schema the YADE and LIGGGHTS drivers take from the module is the native runner's
(ctest python_result_schema; run/result_schema.cpp):
  - clump2d.series_columns() is the header of a native series.csv, and series_units() names each;
  - clump2d.shear_metrics() on hand-made rows gives the values worked out by hand (peak row,
    eps_v at 18 % between the bracketing rows, residual over the last 2 %, None below 18 %);
  - on a native biaxial run it gives summary.json's values (to the 10 digits series.csv keeps);
  - validation/clump2d_module.shear_metrics (what the drivers call) leaves out rows that are not
    numbers (LIGGGHTS writes "nan" where it has no value);
  - clump2d.lateral_stress_reason and clump2d_module.mark_lateral_stress: a driver's shear whose servo
    lost sigma3 (mean error above 10 %) is marked invalid with the native protocol's reason.

    test_result_schema.py MODULE_DIR SCRATCH_DIR
"""
import csv
import json
import math
import os
import pathlib
import sys

os.environ["CLUMP2D_PYTHON"] = sys.argv[1]
from validation import clump2d_module  # noqa: E402  (the repository on PYTHONPATH, tests/scripts.cmake)

clump2d = clump2d_module.import_clump2d()
REPO = pathlib.Path(__file__).resolve().parents[2]

scratch = pathlib.Path(sys.argv[2])
scratch.mkdir(parents=True, exist_ok=True)
failures = []


def check(name, ok, detail=""):
    print("%-48s %s %s" % (name, "ok" if ok else "FAILED", detail))
    if not ok:
        failures.append(name)


# Hand-made rows: the peak is the 0.5 at eps_a 0.1; eps_v at 0.18 = 0.01 + 0.8 (0.03 - 0.01) = 0.026;
# the residual window [0.18, 0.2] holds the rows at 0.19 and 0.2: asin((0.42 + 0.40) / 2).
stage = ["consolidate", "shear", "shear", "shear", "shear"]
eps_a = [0.0, 0.0, 0.1, 0.19, 0.2]
eps_v = [0.0, 0.0, 0.01, 0.028, 0.03]
sin_phi = [0.9, 0.1, 0.5, 0.42, 0.40]
m = clump2d.shear_metrics(stage, [0, 0, 0.1, 0.17, 0.2], eps_v, sin_phi)
check("hand rows: dilation between 0.17 and 0.2", abs(m["dilation_at_18"] - (0.028 + (0.18 - 0.17) / 0.03 * 0.002)) < 1e-15,
      str(m["dilation_at_18"]))
m = clump2d.shear_metrics(stage, eps_a, eps_v, sin_phi)
check("hand rows: peak of the shear rows only", m["sin_phi_max"] == 0.5 and m["eps_a_at_peak"] == 0.1, str(m))
check("hand rows: phi_max", abs(m["phi_max_deg"] - 30.0) < 1e-12, str(m["phi_max_deg"]))
check("hand rows: dilation at 18 %", abs(m["dilation_at_18"] - (0.01 + 0.8 / 0.9 * 0.018)) < 1e-15, str(m["dilation_at_18"]))
check("hand rows: residual over the last 2 %", abs(m["phi_residual_deg"] - math.degrees(math.asin(0.41))) < 1e-12,
      str(m["phi_residual_deg"]))
check("hand rows: final strain and eps_v", m["eps_a_final"] == 0.2 and m["eps_v_final"] == 0.03)
# Rows 1 % of strain apart: each 0.5 % window holds one row, so the smoothed peak is the peak.
check("hand rows: smoothed peak", abs(m["phi_max_smoothed_deg"] - 30.0) < 1e-12, str(m["phi_max_smoothed_deg"]))
short = clump2d.shear_metrics(["shear", "shear"], [0.0, 0.1], [0.0, 0.01], [0.2, 0.3])
check("below 18 %: dilation None", short["dilation_at_18"] is None, str(short))
check("no shear row: None", clump2d.shear_metrics(["compact"], [0.0], [0.0], [0.1]) is None)
try:
    clump2d.shear_metrics(["shear"], [0.0, 0.1], [0.0], [0.1])
    check("unequal lengths refused", False)
except ValueError:
    check("unequal lengths refused", True)

# A native biaxial run: columns, units and summary values.
out = scratch / "small_mu05"
code, msg = clump2d.run_to_dir(str(REPO / "cases" / "biaxial" / "small_mu05.toml"), str(out))
check("native run finished", code == 0, msg)
with (out / "series.csv").open() as f:
    rows = list(csv.DictReader(f))
header = (out / "series.csv").read_text().splitlines()[0].split(",")
check("series_columns() is the series.csv header", clump2d.series_columns() == header)
units = clump2d.series_units()
check("series_units() names every column", sorted(units) == sorted(header))
summary = json.loads((out / "summary.json").read_text())
mine = clump2d_module.shear_metrics(rows)
for k in ("sin_phi_max", "phi_max_deg", "eps_a_at_peak", "dilation_at_18", "phi_residual_deg", "eps_a_final", "eps_v_final"):
    a, b = mine[k], summary[k]
    check("native run: %s" % k, a is not None and b is not None and abs(a - b) <= 1e-8 * max(1.0, abs(b)), "%r vs %r" % (a, b))
rows_nan = [dict(r) for r in rows]
rows_nan[len(rows_nan) // 2]["sin_phi"] = "nan"
check("driver helper skips rows that are not numbers", clump2d_module.shear_metrics(rows_nan)["phi_max_deg"] > 0)

# A shear that lost sigma3: the drivers mark their summary with the native protocol's reason.
why = clump2d.lateral_stress_reason(0.105, 0.375)
check("lateral stress: 10.5 % mean is not a result", "stage shear did not hold the lateral stress" in why
      and "10.5 %" in why and "max 38 %" in why, why)
check("lateral stress: 9.9 % mean is one", clump2d.lateral_stress_reason(0.099, 0.9) == "")
s = clump2d_module.mark_lateral_stress({"invalid_reasons": ["earlier"]}, 0.2, 0.5)
check("driver helper marks the summary invalid", s.get("valid") is False and s["invalid_reasons"][0] == "earlier"
      and "lateral stress" in s["invalid_reasons"][1], str(s))
check("driver helper leaves a held or unknown servo alone",
      clump2d_module.mark_lateral_stress({}, 0.02, 0.3) == {} and clump2d_module.mark_lateral_stress({}, None, None) == {})

# The spike check the drivers apply (clump2d_module.shear_results -> the module's peak_spike_reason):
# the YADE shear of the split route (0.3 % of axial strain, still rising at its last row) is not a
# spike; one sample 10 deg above a rising curve at its last row is.
split_rows = [{"stage": "shear", "eps_a": e, "eps_v": 0.0, "sin_phi": s} for e, s in (
    (0.0, 0.04606323531), (0.0006040381836, 0.06240065657), (0.001207866105, 0.08435337672),
    (0.001811694026, 0.1151025621), (0.002415521947, 0.1450749864), (0.003001235031, 0.1736208317))]
r = clump2d_module.shear_results(split_rows)
check("rising into the last row: not a spike", r.get("valid", True) is True and r["phi_peak_trend_deg"] is not None, str(r))
rise = [{"stage": "shear", "eps_a": 1e-4 * i, "eps_v": 0.0, "sin_phi": 0.05 + 20.0 * 1e-4 * i} for i in range(101)]
rise[-1]["sin_phi"] = math.sin(math.radians(math.degrees(math.asin(rise[-1]["sin_phi"])) + 10.0))
r = clump2d_module.shear_results(rise)
check("one sample above the trend at the last row: a spike", r.get("valid") is False and
      "the peak is a spike" in r["invalid_reasons"][0], str(r.get("invalid_reasons")))
check("summary without the trend key: the smoothed rule", clump2d.peak_spike_reason(
    {"phi_max_deg": 10.0, "eps_a_at_peak": 0.003, "phi_max_smoothed_deg": 6.0}) != "")

print("python_result_schema: %s" % ("ok" if not failures else "FAILED: " + ", ".join(failures)))
sys.exit(1 if failures else 0)
