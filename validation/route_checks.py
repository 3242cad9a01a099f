#!/usr/bin/python3.11
"""What the cross-engine routes refuse, and the split they offer instead (ctest yade_route_checks,
liggghts_route_checks; issue 16, part 6). On a small four-stage scene of each engine
(validation/yade/cases/route_four_stage.toml, validation/liggghts/cases/route_four_stage.toml):

  four_stage_refused   the route exits 2 on the scene, saying why and printing the split command;
  ensemble_guards      validation/ensemble_check.py refuses replicas of a scene whose dt comes from
                       critical_timestep, replicas that report another dt than they were given, and
                       replicas that are identical (the failure of c1806a7: sd 0, nothing widened);
  springs_refused      (LIGGGHTS) --stage shear from the consolidated state exits 2 naming the loaded
                       tangential springs (LIGGGHTS cannot be given them);
  export_dt            (LIGGGHTS) `clump2d export SCENE --from STATE` gives the dt `clump2d run --from`
                       runs with (the scene has critical_timestep: restored, not re-estimated);
  split_runs           ROUTE SCENE --out OUT --split (LIGGGHTS: with --approximate, and the dropped
                       springs listed in mapping_notes) writes the native four stages and the
                       engine's shear;
  split_same_dt        the engine's shear ran with the native run's dt, bit for bit;
  split_compare        the compare command the split printed runs as printed: (YADE) exit 0 against
                       cross_engine.toml with no --allow-invalid (both runs valid: a shear still
                       rising at its last row is no spike); (LIGGGHTS) a verdict, 0 or 1;
  split_agrees         (YADE) the two shear curves (0.3 % of axial strain, before any chaotic
                       separation) agree: max |d sin(phi)| <= 0.01 (measured 0.002). For LIGGGHTS
                       the same number is reported, not judged: --approximate zeroed the springs,
                       and that alone moves sin(phi) by ~0.03 here, which is why it is refused by
                       default.

  /usr/bin/python3.11 -m validation.route_checks --engine yade|liggghts --clump2d build/bin/clump2d --work DIR
"""
from __future__ import annotations

import argparse
import json
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
from validation import ensemble_check  # shear_sin_phi, interp

ROUTES = {"yade": ["yade", "-n", "-j1", "-x", str(HERE / "yade" / "run_case.py")],
          "liggghts": [str(HERE / "liggghts" / "run_case")]}
MAX_D_SIN_PHI = 0.01


def split_compare(eng, text, run, w):
    """The compare command the split printed, run as printed on what it wrote. For YADE the pair is
    valid on both sides (a shear still rising at its last row is not a spike), so no
    --allow-invalid, and it passes cross_engine.toml; LIGGGHTS' --approximate pair must give a
    verdict (0 or 1), not a refusal."""
    lines = text.splitlines()
    printed = [lines[i + 1].strip() for i, ln in enumerate(lines[:-1]) if ln.rstrip().endswith("compare with")]
    if not printed:
        return False, "no compare command printed; see %s" % (w / "split.log")
    code, _ = run(shlex.split(printed[-1]) + ["--no-plot"], "split_compare.log")
    ok = code == 0 and "--allow-invalid" not in printed[-1] if eng == "yade" else code in (0, 1)
    return ok, "exit %d of `%s`; see %s" % (code, printed[-1], w / "split_compare.log")


def write_results(eng, w, results, info):
    """The checks printed one a line and written to route_checks.json."""
    for k, (ok, why) in results.items():
        print("route_checks %s: %s %s (%s)" % (eng, k, "ok" if ok else "FAILED", why))
    for k, v in info.items():
        print("route_checks %s: %s: %s (information)" % (eng, k, v))
    (w / "route_checks.json").write_text(json.dumps({k: {"pass": bool(v[0]), "detail": v[1]} for k, v in
                                                     results.items()}, indent=1) + "\n")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--engine", choices=sorted(ROUTES), required=True)
    ap.add_argument("--clump2d", required=True)
    ap.add_argument("--work", type=Path, required=True)
    args = ap.parse_args()
    eng, w, clump2d = args.engine, args.work.resolve(), os.path.abspath(args.clump2d)
    shutil.rmtree(w, ignore_errors=True)
    w.mkdir(parents=True)
    scene = HERE / eng / "cases" / "route_four_stage.toml"
    route = ROUTES[eng] + (["--clump2d", clump2d] if eng == "liggghts" else [])
    env = dict(os.environ, CLUMP2D_BIN=clump2d)
    results, info = {}, {}

    def run(cmd, log):
        r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env, timeout=600)
        (w / log).write_text(r.stdout + r.stderr)
        return r.returncode, r.stdout + r.stderr

    code, text = run(route + [scene, "--out", w / "refused"], "four_stage.log")
    results["four_stage_refused"] = (code == 2 and "only the shear stage is mapped" in text and "Why:" in text
                                     and "--split" in text and "clump2d run" in text,
                                     "exit %d; see %s" % (code, w / "four_stage.log"))

    native = w / "native"
    code, text = run([clump2d, "run", scene, "--out", native, "--quiet"], "native.log")
    state = native / "state_2_consolidate.state"
    if code != 0 or not state.exists():
        print(text)
        raise SystemExit("route_checks: the native run failed (exit %d)" % code)
    dt_native = json.loads((native / "summary.json").read_text())["dt_s"]
    guards = []
    for what, call in (("critical_timestep scene", lambda: ensemble_check.replica_overrides(scene, 1)),
                       ("identical replicas", lambda: ensemble_check.check_replicas(
                           [native, native], [{"scene": {"dt": dt_native}}] * 2)),
                       ("dt not the one given", lambda: ensemble_check.check_replicas(
                           [native], [{"scene": {"dt": ensemble_check.ulps(dt_native, 1)}}]))):
        try:
            call()
            guards.append("%s accepted" % what)
        except ensemble_check.EnsembleError:
            pass
    results["ensemble_guards"] = (not guards, ", ".join(guards) or "all three refused")
    if eng == "liggghts":
        code, text = run(route + [scene, "--stage", "shear", "--from", state, "--out", w / "springs"], "springs.log")
        results["springs_refused"] = (code == 2 and "non-zero tangential spring" in text,
                                      "exit %d; see %s" % (code, w / "springs.log"))
        code, text = run([clump2d, "export", scene, "--from", state, "--out", w / "export.json"], "export.log")
        dt_export = json.loads((w / "export.json").read_text())["dt"] if code == 0 else None
        results["export_dt"] = (dt_export == dt_native, "export %r s, native run %r s" % (dt_export, dt_native))

    split = w / "split"
    code, text = run(route + (["--approximate"] if eng == "liggghts" else []) + [scene, "--out", split, "--split"],
                     "split.log")
    other = split / eng
    ok = code == 0 and (split / "native" / "summary.json").exists() and (other / "summary.json").exists()
    results["split_runs"] = (ok, "exit %d; see %s" % (code, w / "split.log"))
    if ok:
        s_other = json.loads((other / "summary.json").read_text())
        if eng == "liggghts":
            notes = s_other.get("mapping_notes", [])
            ok = any("tangential spring" in n and "dropped" in n for n in notes)
            results["split_runs"] = (ok, "mapping_notes: %s" % notes)
        results["split_same_dt"] = (s_other["dt_s"] == dt_native, "%s %r s, native %r s" % (eng, s_other["dt_s"],
                                                                                           dt_native))
        results["split_compare"] = split_compare(eng, text, run, w)
        ea, sn = ensemble_check.shear_sin_phi(split / "native")
        eo, so = ensemble_check.shear_sin_phi(other)
        gaps = [abs(y - x) for e, y in zip(eo, so) if (x := ensemble_check.interp(ea, sn, e)) is not None]
        worst = max(gaps) if gaps else float("inf")
        detail = "max |d sin_phi| %.4f over %d rows" % (worst, len(gaps))
        if eng == "liggghts":
            info["split_d_sin_phi_springs_dropped"] = detail
        else:
            results["split_agrees"] = (worst <= MAX_D_SIN_PHI, detail + " (<= %g)" % MAX_D_SIN_PHI)
    write_results(eng, w, results, info)
    passed = all(v[0] for v in results.values())
    print("route_checks %s: %s" % (eng, "PASS" if passed else "FAIL"))
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())
