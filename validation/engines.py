"""What the cross-engine drivers share about the native engines' parameters, in one place.

The tables that map each native engine type onto another code live beside their driver
(validation/yade/mapping.py, validation/liggghts/mapping.py); the rules here are the native ones
they all read the exported parameters with."""
from __future__ import annotations

# The contact laws' element-wall friction is `wall_mu`, absent = the grains' `mu` (the C++ source:
# kWallMuAbsent in plugin/coulomb_friction.cpp; `clump2d help LAW` prints "optional (absent = mu)").
# A stage's friction override (compact_mu, ...) replaces mu for grain-grain contacts only.

LAWS_WITH_WALL_MU = ("linear_spring", "yade_cundall_strack", "liggghts_hooke_stiffness", "liggghts_hertz",
                     "hertz_mindlin")


def wall_mu(params: dict) -> float:
    """The element-wall friction coefficient of a law's exported parameters (absent = mu)."""
    return float(params["wall_mu"]) if params.get("wall_mu") is not None else float(params["mu"])
