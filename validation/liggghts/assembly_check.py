#!/usr/bin/python3.11
"""Assembly-level cross-check, setup (a) (ctest -L liggghts): prepares ~150 clumped grains natively
(assembly_prep.toml: compaction, consolidation to sigma0 with mu = 0 so that no tangential spring is
loaded), then shears the same starting state to eps_a = 10 % natively and in LIGGGHTS 2-D fix rigid
(assembly_shear.toml) and compares: |d sin(phi)_peak| <= 0.02, RMS d sin(phi) <= 0.03,
|d eps_v at 10 %| <= 0.005 (the issue's bounds). Writes WORK/comparison.json.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import compare_series  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--clump2d", required=True)
    ap.add_argument("--work", type=Path, required=True)
    ap.add_argument("--max-peak", type=float, default=0.02)
    ap.add_argument("--max-rms", type=float, default=0.03)
    ap.add_argument("--max-epsv", type=float, default=0.005)
    args = ap.parse_args()
    w = args.work
    cases = HERE / "cases"
    run = lambda cmd: subprocess.run([str(c) for c in cmd], check=True)
    run([args.clump2d, "run", cases / "assembly_prep.toml", "--out", w / "prep", "--quiet"])
    state = w / "prep" / "state_2_consolidate.state"
    run([args.clump2d, "run", cases / "assembly_shear.toml", "--from", state, "--out", w / "native", "--quiet"])
    run([sys.executable, HERE / "run_case.py", cases / "assembly_shear.toml", "--from", state, "--out", w / "liggghts",
         "--clump2d", args.clump2d])
    r = compare_series.compare(w / "native", w / "liggghts", 0.1)
    lig = json.loads((w / "liggghts" / "summary.json").read_text())
    r.update({k: lig.get(k) for k in ("servo_interval_steps", "servo_gain_per_interval", "servo_max_error",
                                       "servo_mean_error", "wall_time_s")})
    (w / "comparison.json").write_text(json.dumps(r, indent=2) + "\n")
    print(json.dumps(r, indent=2))
    ok = (abs(r["d_sin_phi_peak"]) <= args.max_peak and r["rms_d_sin_phi"] <= args.max_rms
          and abs(r["d_eps_v_end"]) <= args.max_epsv and r["strain_compared"] >= 0.099)
    print("assembly_check: %s (|d peak| %.4f <= %.3f, rms %.4f <= %.3f, |d eps_v| %.5f <= %.4f)" % (
        "PASS" if ok else "FAIL", abs(r["d_sin_phi_peak"]), args.max_peak, r["rms_d_sin_phi"], args.max_rms,
        abs(r["d_eps_v_end"]), args.max_epsv))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
