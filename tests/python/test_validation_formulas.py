#!/usr/bin/python3.11
"""ctest validation_formulas: the drivers' row formulas (validation/formulas.py) are the native rows'.

Usage: test_validation_formulas.py CLUMP2D_BINARY SCRATCH_DIR   (the repository on PYTHONPATH,
CLUMP2D_PYTHON the module's directory; tests/scripts.cmake sets both)

  * double for double: p, q and sin_phi from a native row's own sxx, syy, sxy (the module's
    Simulation.observe(), full precision) equal the row's, over a periodic biaxial run's steps, with
    stresses of both signs and a shear stress;
  * print precision: the reference set's stored series.csv (tests/reference/expected, %.10g) has its
    p, q, sin_phi and eps_v where the formulas put them from its sxx, syy, sxy, eps_xx, eps_yy;
  * a hand case: pure shear, a zero stress (sin_phi 0, not nan) and the strains of a known box.
"""
import csv
import math
import os
import sys
from pathlib import Path

from validation import clump2d_module, formulas

REPO = Path(__file__).resolve().parents[2]
failures = []


def check(name, ok, detail=""):
    print("%-60s %s %s" % (name, "ok" if ok else "FAILED", detail))
    if not ok:
        failures.append(name)


def exact_against_module():
    clump2d = clump2d_module.import_clump2d()
    sim = clump2d.Simulation(str(REPO / "tests/reference/scenes/biaxial_periodic.toml"))
    rows, worst = 0, []
    for _ in range(40):
        sim.step(25)
        r = sim.observe()
        got = formulas.stress_invariants(r["sxx"], r["syy"], r["sxy"])
        rows += 1
        for k in ("p", "q", "sin_phi"):
            if got[k] != r[k]:
                worst.append("step %d %s: formulas %r, native %r" % (r["step"], k, got[k], r[k]))
    check("p, q, sin_phi equal the native row's (%d rows)" % rows, not worst, "; ".join(worst[:3]))


def close(a, b, rel=2e-9, abs_=1e-300):
    return abs(a - b) <= rel * max(abs(a), abs(b)) + abs_


def printed_series():
    expected = REPO / "tests/reference/expected"
    n, bad = 0, []
    for series in sorted(expected.glob("*/series.csv")):
        with series.open() as f:
            for r in csv.DictReader(f):
                try:
                    v = {k: float(r[k]) for k in ("sxx", "syy", "sxy", "p", "q", "sin_phi", "eps_xx", "eps_yy",
                                                  "eps_v")}
                except (KeyError, ValueError):
                    continue
                if not all(math.isfinite(x) for x in v.values()):
                    continue
                n += 1
                got = formulas.stress_invariants(v["sxx"], v["syy"], v["sxy"])
                # p and q to print precision of the stresses (the largest of them sets the scale).
                scale = max(abs(v["sxx"]), abs(v["syy"]), abs(v["sxy"]))
                for k in ("p", "q"):
                    if abs(got[k] - v[k]) > 2e-9 * scale + 1e-300:
                        bad.append("%s step %s %s: %r vs %r" % (series.parent.name, r["step"], k, got[k], v[k]))
                if v["p"] > 1e-6 * scale and not close(got["sin_phi"], v["sin_phi"], 1e-8 * scale / v["p"] + 1e-9):
                    bad.append("%s step %s sin_phi: %r vs %r" % (series.parent.name, r["step"], got["sin_phi"],
                                                                 v["sin_phi"]))
                # eps_v of a rectangular domain from its two strains (sizes relative to the reference).
                if "periodic" in series.parent.name or "walls" in series.parent.name:
                    e = formulas.strains(math.exp(-v["eps_xx"]), math.exp(-v["eps_yy"]), 1.0, 1.0)
                    if abs(e["eps_v"] - v["eps_v"]) > 1e-8:
                        bad.append("%s step %s eps_v: %r vs %r" % (series.parent.name, r["step"], e["eps_v"],
                                                                   v["eps_v"]))
    check("reference series.csv rows recomputed (%d rows)" % n, n > 0 and not bad, "; ".join(bad[:3]))


def hand_cases():
    pure = formulas.stress_invariants(0.0, 0.0, 2.0)
    check("pure shear: p 0, q 2, sin_phi 0", pure == {"p": 0.0, "q": 2.0, "sin_phi": 0.0}, repr(pure))
    zero = formulas.stress_invariants(0.0, 0.0, 0.0)
    check("no stress: sin_phi 0 (not nan)", zero["sin_phi"] == 0.0, repr(zero))
    biax = formulas.stress_invariants(3.0, 1.0, 0.0)
    check("sxx 3, syy 1: p 2, q 1, sin_phi 0.5", biax == {"p": 2.0, "q": 1.0, "sin_phi": 0.5}, repr(biax))
    e = formulas.strains(0.9, 1.1, 1.0, 1.0)
    check("box 0.9 x 1.1 of 1 x 1: eps_xx, eps_yy, eps_v",
          close(e["eps_xx"], -math.log(0.9)) and close(e["eps_yy"], -math.log(1.1)) and close(e["eps_v"], -0.01)
          and e["eps_a"] == e["eps_yy"], repr(e))
    check("no reference size: no strains", formulas.strains(1.0, 1.0, 0.0, 1.0) == {})
    w, h, a = formulas.cell_size(2.0, 0.0, 0.0, 3.0)
    check("cell h = diag(2, 3): 2 x 3, area 6", (w, h, a) == (2.0, 3.0, 6.0), repr((w, h, a)))


def main():
    os.makedirs(sys.argv[2], exist_ok=True)
    hand_cases()
    printed_series()
    exact_against_module()
    if failures:
        print("validation_formulas: %d failed: %s" % (len(failures), ", ".join(failures)))
        return 1
    print("validation_formulas: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
