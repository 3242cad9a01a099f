"""The native engines onto YADE 2023.02a: one table entry per engine type (ENGINE_MAP), each setting
what validation/yade/run_case.py builds the twin from (the case's law, damping, gravity, protocol).
The reasons and the measured differences are in validation/README.md. Imported under YADE's
interpreter only through run_case.py; nothing here imports yade."""
from __future__ import annotations

import sys
from pathlib import Path

from validation import split_route


def _law(case, typ, prm):
    if case.law is not None:
        raise SystemExit("run_case.py: only one contact law can be mapped")
    case.law = (typ, prm)
    if typ == "linear_spring":
        case.mapping["notes"].append(
            "linear_spring mapped to Law2_ScGeom_FrictPhys_CundallStrack: the native frame law "
            "differs in the shear rotation and relative velocity (use yade_cundall_strack for a "
            "term-by-term match)")
        if "cohesion" in prm.get("_given", []):
            raise SystemExit("run_case.py: linear_spring cohesion has no mapping here")


def _local_damping(case, typ, prm):
    case.damping = float(prm["lambda"])
    if prm.get("velocity") != "predicted":
        case.mapping["notes"].append(
            "local_damping velocity='%s' but NewtonIntegrator uses v + a dt/2 ('predicted')" % prm.get("velocity"))


def _gravity(case, typ, prm):
    case.gravity = tuple(prm["acceleration"])


def _global_damping(case, typ, prm):
    case.global_alpha = float(prm["alpha"])
    case.mapping["notes"].append(
        "global_damping: a PyRunner before NewtonIntegrator adds -alpha m v and -alpha I omega to each "
        "clump, v the fluctuation velocity (vel - velGrad pos, as the native grain velocity), every step")


def _built_in(case, typ, prm):
    """verlet_collider, leapfrog, critical_timestep: YADE's own collider, NewtonIntegrator, the exported dt."""


def _biaxial(case, typ, prm):
    case.protocol = prm
    stage = prm.get("start_stage", "compact")
    if case.stage_override == "shear":
        prm["start_stage"] = "shear"
        case.mapping["notes"].append("--stage shear: the scene's shear stage (start_stage = \"%s\" in the "
                                     "file) from the consolidated state given" % stage)
    elif stage != "shear":
        sys.stderr.write("run_case.py: " + split_route.refusal("yade", case.route_command(), Path(case.path),
                                                              Path(case.out), stage) + "\n")
        sys.exit(2)


# Native engine type -> what it sets on the case; a type not listed has no YADE mapping.
ENGINE_MAP = {
    "yade_cundall_strack": _law,
    "linear_spring": _law,
    "hertz_mindlin": _law,
    "local_damping": _local_damping,
    "gravity": _gravity,
    "global_damping": _global_damping,
    "verlet_collider": _built_in,
    "leapfrog": _built_in,
    "critical_timestep": _built_in,
    "biaxial_protocol": _biaxial,
}


def map_engine(case, typ: str, prm: dict) -> None:
    if typ not in ENGINE_MAP:
        raise SystemExit("run_case.py: engine '%s' has no YADE mapping (mapped: %s)" % (typ, ", ".join(ENGINE_MAP)))
    ENGINE_MAP[typ](case, typ, prm)
