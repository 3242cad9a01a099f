#!/usr/bin/python3.11
"""The split of a four-stage biaxial scene for the cross-engine routes (validation/yade/run_case.py,
validation/liggghts/run_case.py), which map only the shear stage of biaxial_protocol.

A scene whose biaxial_protocol starts before the shear (start_stage = "compact", the default) is
refused with the reasons of the engine (STAGE_REASONS) and the one command that runs the split:

  1. natively, the scene as it is: `clump2d run SCENE --out OUT/native` runs all four stages and
     writes the stage-end state OUT/native/state_2_consolidate.state (a stage-end state is an exact
     continuation point: the native shear stage continues from it);
  2. the engine's shear of the same scene from that state: `ROUTE SCENE --stage shear --from STATE
     --out OUT/ENGINE` (--stage shear maps the scene's shear stage whatever its start_stage);
  3. the comparison of the two shear curves: `clump2d compare OUT/native OUT/ENGINE --tolerance
     validation/tolerances/cross_engine.toml --out OUT/compare`.

`ROUTE SCENE --out OUT --split` does 1 and 2 and prints 3 as it runs on what 1 and 2 wrote: with
--allow-invalid, and the reasons, when one of the two runs is marked invalid.
"""
from __future__ import annotations

import json
import shlex
import subprocess
import tomllib
from pathlib import Path

# Why each engine's route does not map compaction, equilibration and consolidation, as it tells
# the user. Shared by both: the stages end on native criteria (mean Love stress for compaction;
# unbalanced-force ratio every check_interval steps; consolidate_tolerance held consolidate_hold
# checks), driven by the native PI servo on the Love stress with its affine stiffness estimate, and
# change friction on existing contacts at stage changes (compact_mu, equilibrate_mu,
# consolidate_mu). The result of a preparation is a packing, and the packing depends on the whole
# path chaotically: an engine's own preparation would start its shear from another packing, and the
# cross-check would then measure packing-to-packing scatter (sd 0.040 of the peak over 5 native
# packings, validation/README.md) instead of the two engines from one state (round-off sd
# 0.008-0.018). The shear stage is mapped because what it compares there, sigma_xx held at sigma0
# under one axial rate, is a boundary condition both engines meet.
COMMON = ("the stages before the shear end on the native criteria (mean Love stress; unbalanced-force ratio every "
          "check_interval steps; consolidate_tolerance held consolidate_hold checks) under the native PI servo and "
          "change friction on existing contacts (compact_mu, equilibrate_mu, consolidate_mu); their result, the "
          "packing, depends chaotically on that path, so an engine's own preparation would start its shear from "
          "another packing and the check would measure packing-to-packing scatter instead of the engines")
STAGE_REASONS = {
    "yade": ("YADE's PeriTriaxController can compact a periodic cell, but it is another controller (its own "
             "stiffness estimate, a predicted stress, its own unbalanced force), and " + COMMON),
    "liggghts": ("LIGGGHTS has no granular barostat (the shear's lateral stress is a servo in the input script, "
                 "one `run` per interval) and no counterpart of local_damping, which the preparations use to meet "
                 "the unbalanced-force criteria; and " + COMMON),
}

ENGINE_DIR = {"yade": "yade", "liggghts": "liggghts"}


def start_stage(protocol: dict) -> str:
    return protocol.get("start_stage", "compact")


# The cross-engine tolerances the README's route judges a pair with (validation/README_compare.md).
TOLERANCE = Path(__file__).resolve().parent / "tolerances" / "cross_engine.toml"


def commands(engine: str, route: list[str], scene: Path, out: Path, clump2d: str = "clump2d",
             allow_invalid: bool = False) -> list[str]:
    """The split as shell commands: native four stages, the engine's shear, the comparison (with
    --allow-invalid when a run of the pair is marked invalid: compare refuses it otherwise)."""
    state = out / "native" / "state_2_consolidate.state"
    q = lambda parts: " ".join(shlex.quote(str(p)) for p in parts)
    return [q([clump2d, "run", scene, "--out", out / "native"]),
            q(route + [scene, "--stage", "shear", "--from", state, "--out", out / ENGINE_DIR[engine]]),
            q([clump2d, "compare", out / "native", out / ENGINE_DIR[engine], "--tolerance", TOLERANCE]
              + (["--allow-invalid"] if allow_invalid else []) + ["--out", out / "compare"])]


def invalid_runs(dirs: list[Path]) -> list[str]:
    """'DIR: reasons' for each run whose summary.json says "valid": false (as compare reads it)."""
    found = []
    for d in dirs:
        s = json.loads((d / "summary.json").read_text())
        if s.get("valid", True) is not True:
            found.append("%s: %s" % (d, "; ".join(s.get("invalid_reasons") or ["invalid"])))
    return found


def refusal(engine: str, route: list[str], scene: Path, out: Path, stage: str, hint: str = "") -> str:
    """The message of a route that is given a scene starting at `stage` (not the shear); `hint`: what
    the engine's shear will need of the consolidated state."""
    c = commands(engine, route, scene, out)
    return ("biaxial_protocol start_stage = \"%s\": only the shear stage is mapped to %s. Why: %s.\n"
            "Run the split (native preparation, then the %s shear from its consolidated state) with\n  %s\n"
            "which runs\n  %s\n  %s\nthen compare with\n  %s%s" % (
                stage, engine, STAGE_REASONS[engine], engine, " ".join(shlex.quote(str(p)) for p in
                                                                     route + [scene, "--out", out, "--split"]),
                c[0], c[1], c[2], ("\n" + hint) if hint else ""))


def snapshots_on(scene: Path) -> bool:
    return bool(tomllib.loads(Path(scene).read_text()).get("scene", {}).get("snapshots", True))


def run(engine: str, route: list[str], scene: Path, out: Path, clump2d: str) -> int:
    """Runs the split (steps 1 and 2 of the module's doc) and prints the comparison command."""
    if not snapshots_on(scene):
        print("split: %s sets [scene] snapshots = false, so the native run would write no stage-end state; set it "
              "to true" % scene)
        return 2
    c = commands(engine, route, scene, out, clump2d)
    native = subprocess.run([clump2d, "run", str(scene), "--out", str(out / "native"), "--quiet"])
    state = out / "native" / "state_2_consolidate.state"
    if native.returncode != 0 or not state.exists():
        print("split: the native run (%s) exited %d%s" % (c[0], native.returncode,
                                                          "" if state.exists() else " without %s" % state))
        return native.returncode or 1
    shear = subprocess.run(route + [str(scene), "--stage", "shear", "--from", str(state), "--out",
                                    str(out / ENGINE_DIR[engine])])
    if shear.returncode != 0:
        print("split: the %s shear (%s) exited %d" % (engine, c[1], shear.returncode))
        return shear.returncode
    # The command printed is the one that runs on these two directories: compare refuses a run
    # marked invalid unless told --allow-invalid, so the flag is there exactly when it is needed,
    # with the reason.
    invalid = invalid_runs([out / "native", out / ENGINE_DIR[engine]])
    c = commands(engine, route, scene, out, clump2d, allow_invalid=bool(invalid))
    print("split: native four stages in %s, %s shear in %s; compare with\n  %s" % (
        out / "native", engine, out / ENGINE_DIR[engine], c[2]))
    if invalid:
        print("split: --allow-invalid because compare refuses a run marked invalid; the comparison marks it "
              "INVALID and is no cross-check of it:\n  " + "\n  ".join(invalid))
    return 0
