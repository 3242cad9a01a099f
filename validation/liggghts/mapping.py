"""The native engines onto LIGGGHTS 3.8: one table entry per engine type (ENGINE_MAP), and the pair
style lines of the mapped law. Used by validation/liggghts/run_case.py (setup a) and
multisphere_setup.py (setup b); mapping details and known differences: validation/README.md,
LIGGGHTS section."""
from __future__ import annotations

from validation.engines import wall_mu


class MappingError(Exception):
    """The scene has no faithful LIGGGHTS counterpart (the driver exits 2 naming it)."""


def law_lines(law: dict) -> list:
    """The pair style and its properties: hooke/stiffness (kn, kt, gamman given) or hertz (moduli and
    restitution given), tangential history, no tangential damping; rolling_friction epsd2 with
    rolling_resistance."""
    lines = law_model_lines(law)
    if law.get("mu_r") is not None:
        lines.insert(-1, "fix rf all property/global coefficientRollingFriction peratomtypepair 1 %.17g" % law["mu_r"])
        lines[-1] = lines[-1].replace(" tangential history ", " tangential history rolling_friction epsd2 ")
    return lines


def law_model_lines(law: dict) -> list:
    if law.get("model") == "hertz":
        # hard_particles: LIGGGHTS refuses youngsModulus > 1e9 Pa in SI units without it
        return ["hard_particles yes",
                "fix ym all property/global youngsModulus peratomtype %.17g" % law["young"],
                "fix pr all property/global poissonsRatio peratomtype %.17g" % law["poisson"],
                "fix er all property/global coefficientRestitution peratomtypepair 1 %.17g" % law["restitution"],
                "fix mu all property/global coefficientFriction peratomtypepair 1 %.17g" % law["mu"],
                "pair_style gran model hertz tangential history limitForce on tangential_damping off"]
    return ["fix kn all property/global kn peratomtypepair 1 %.17g" % law["kn"],
            "fix kt all property/global kt peratomtypepair 1 %.17g" % law["kt"],
            "fix gn all property/global gamman peratomtypepair 1 %.17g" % law["gamma_n"],
            "fix gt all property/global gammat peratomtypepair 1 0",
            "fix mu all property/global coefficientFriction peratomtypepair 1 %.17g" % law["mu"],
            "pair_style gran model hooke/stiffness tangential history limitForce %s tangential_damping off" %
            ("on" if law["limit_force"] else "off")]


def _no_affine(t: str, p: dict, ex: dict, why: str) -> None:
    if p.get("affine_velocity", 0) and ex["cell"]["periodic"]:
        raise MappingError("%s affine_velocity = true has no LIGGGHTS counterpart%s" % (t, why))


def _hooke_stiffness(m, t, p, ex, approximate):
    _no_affine(t, p, ex, " (fix deform remap x leaves the affine field out of contact velocities)")
    m["law"] = {"kn": p["kn"], "kt": p["kt"], "gamma_n": p["gamma_n"], "mu": p["mu"], "wall_mu": wall_mu(p),
                "limit_force": bool(p["limit_force"])}


def _hertz(m, t, p, ex, approximate):
    _no_affine(t, p, ex, "")
    # Forces per unit thickness of a slab t: LIGGGHTS' with youngsModulus Y / t (plugin/liggghts_hertz.hpp).
    m["law"] = {"model": "hertz", "young": p["young"] / ex["thickness"], "poisson": p["poisson"],
                "restitution": p["restitution"], "mu": p["mu"], "wall_mu": wall_mu(p), "limit_force": True}


def _linear_spring(m, t, p, ex, approximate):
    if not approximate:
        raise MappingError("linear_spring is not hooke/stiffness term by term (scalar shear force carried by "
                           "the frame, not a projected displacement): use liggghts_hooke_stiffness, or pass "
                           "--approximate")
    m["law"] = {"kn": p["kn"], "kt": p["ks"], "gamma_n": 0.0, "mu": p["mu"], "wall_mu": wall_mu(p),
                "limit_force": True}
    m["notes"].append("linear_spring mapped approximately onto hooke/stiffness tangential history")


def _collider(m, t, p, ex, approximate):
    m["skin"] = p["skin"] if p.get("skin", 0) > 0 else p["skin_factor"] * m["rmax"]


def _rolling(m, t, p, ex, approximate):
    if p["kr_factor"] != 1.0:
        raise MappingError("rolling_resistance kr_factor = %g: LIGGGHTS' epsd2 has kr = kt R^2 (kr_factor = 1)"
                           % p["kr_factor"])
    m["mu_r"] = p["mu_r"]


def _timestep(m, t, p, ex, approximate):
    m["notes"].append("critical_timestep: LIGGGHTS uses the exported dt %.6g s" % ex["dt"])


def _protocol(m, t, p, ex, approximate):
    m["protocol"] = dict(p)


def _approximate_only(m, t, p, ex, approximate):
    if not approximate:
        _unmapped(t)
    m["notes"].append("%s has no term-by-term LIGGGHTS counterpart: left out" % t)


def _nothing(m, t, p, ex, approximate):
    """leapfrog: fix rigid integrates with velocity Verlet, the same positions as leapfrog (README)."""


def _unmapped(t: str):
    raise MappingError("engine %s has no LIGGGHTS counterpart in this generator (validation/README.md "
                       "lists the mappings)" % t)


# Native engine type -> what it sets in the mapping (m, the type, its exported params, the export,
# --approximate); a type not listed is refused.
ENGINE_MAP = {
    "verlet_collider": _collider,
    "liggghts_hooke_stiffness": _hooke_stiffness,
    "liggghts_hertz": _hertz,
    "linear_spring": _linear_spring,
    "rolling_resistance": _rolling,
    "leapfrog": _nothing,
    "critical_timestep": _timestep,
    "biaxial_protocol": _protocol,
    "local_damping": _approximate_only,
    "global_damping": _approximate_only,
    "contact_dashpot": _approximate_only,
    "gravity": _approximate_only,
}


def map_engines(ex: dict, approximate: bool) -> dict:
    """Reads the native engine list into the LIGGGHTS settings; refuses what has no counterpart."""
    m = {"law": None, "skin": None, "protocol": None, "notes": [],
         "rmax": max(e[2] for g in ex["grains"] for e in g["elements"])}
    for eng in ex["engines"]:
        t = eng["type"]
        if t not in ENGINE_MAP:
            _unmapped(t)
        ENGINE_MAP[t](m, t, eng["params"], ex, approximate)
        if t == "biaxial_protocol":
            m["protocol_given"] = eng.get("given", [])
    rmax = m.pop("rmax")
    if m["law"] is not None and "mu_r" in m:
        m["law"]["mu_r"] = m["mu_r"]
    if m["law"] is None:
        raise MappingError("the scene lists no contact law LIGGGHTS can run (liggghts_hooke_stiffness, liggghts_hertz)")
    if m["protocol"] is not None and "shear_mu" in m["protocol_given"]:
        # The shear stage's friction (the only stage mapped) is the pair style's coefficientFriction.
        m["notes"].append("biaxial_protocol shear_mu = %g used as coefficientFriction (the law's mu is %g)" % (
            m["protocol"]["shear_mu"], m["law"]["mu"]))
        m["law"]["mu"] = m["protocol"]["shear_mu"]
    if m["skin"] is None:
        m["skin"] = 0.3 * rmax
    return m


def map_contact_history(ex: dict, m: dict, approximate: bool) -> None:
    """Refuses a state whose contacts carry a tangential spring: LIGGGHTS 3.8 cannot be given one.
    pair_gran's history (the spring displacement, 3 values per contact) lives in fix
    contacthistory and starts at zero when a contact is first seen; read_data has no section for
    it, and the only way in, read_restart, needs LIGGGHTS' own binary restart file. Dropping the
    springs would start the LIGGGHTS run from another state (tangential forces zeroed) without a
    word, so that is done only with --approximate and listed in mapping_notes."""
    # A loaded spring is a contact carrying a tangential force (the export's shear_force column,
    # every law's; its history columns hold the spring in the law's own units).
    def shear_forces(rows_key, columns_key):
        cols = ex.get(columns_key, [])
        k = cols.index("shear_force") if "shear_force" in cols else None
        return [abs(p[k]) for p in ex.get(rows_key, []) if k is not None and p[k] != 0.0]
    loaded = shear_forces("touching_pairs", "pair_columns") + shear_forces("touching_wall_pairs", "wall_pair_columns")
    if not loaded:
        return
    largest_force = max(loaded)
    touching = len(ex.get("touching_pairs", [])) + len(ex.get("touching_wall_pairs", []))
    what = ("%d of %d touching contacts carry a non-zero tangential spring (largest tangential force %.3g N/m, "
            "|s| = %.3g m at kt)" % (len(loaded), touching, largest_force, largest_force / m["law"]["kt"]))
    if not approximate:
        raise MappingError(
            what + ": LIGGGHTS 3.8 cannot be given contact history (pair_gran's spring starts at zero on every "
            "contact; read_data has no section for it). Prepare the state with zero springs (biaxial_protocol "
            "consolidate_mu = 0, as validation/liggghts/cases/assembly_prep.toml does), or pass --approximate "
            "to start LIGGGHTS with them set to zero (listed in mapping_notes)")
    m["notes"].append(what + ": dropped, LIGGGHTS starts them at zero (--approximate)")
