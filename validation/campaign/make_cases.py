#!/usr/bin/python3.11
"""Writes the seed paper's campaign as scene files (cases/paper/ by default) from one template.

  make_cases.py [--out cases/paper] [--results runs/paper] [--tiny] [--check]

Per shape series (high, medium, round):
  assembly_<s>.toml   the assembly: high is generated (1000 grains, Fig. 5 grading), medium and
                      round take the high assembly's centroids/orientations/sizes (`from =`, the
                      paper's section 4 procedure)
  <s>_prep.toml       stages 1-2 (compact, equilibrate), shared by every test of the series (the
                      paper: "The first and two stages of these tests were similar")
  <s>_p<P>.toml       stages 3-4 at sigma3 = P MPa, mu = 0.5 (section 5.1, Tables 2-3)
  <s>_mu<M>.toml      stages 3-4 at 1 MPa, mu = M (section 5.2, Tables 4-5); mu = 0.5 at 1 MPa is
                      the p1 case itself (the paper's Tables 2 and 4 share that row), not repeated
plus high_p1_damping_alt.toml, the damping-sensitivity run (the other reading of "5 & 0.01").
A manifest.json lists every case with its series, pressure, friction, rate and inertial number.

Choices the paper leaves open, and what we chose (also in cases/paper/README.md):
  * damping "5 & 0.01": global mass-proportional damping alpha = 5 1/s on the grains' fluctuation
    velocities (BALL/DISC's "damping coefficient", global_damping) and contact dashpots at 0.01 of
    critical (contact_dashpot zeta_n = zeta_t = 0.01). Alternative (damping_alt): alpha = 0.01 1/s
    and zeta = 0.05 (the numbers read the other way round, 5 % of critical).
  * rates: the paper's 0.005 (compaction), 0.0005 (shear), 0.0001 (shear at 0.1 MPa) carry no
    unit; we read them as 1/s x 1000: 5, 0.5 and 0.1 1/s. That keeps the paper's ratios and gives
    I = rate d sqrt(rho / sigma3) <= 7.3e-4 < 1e-3 for d = 23 mm (the largest case: 0.5 MPa).
  * stage 1 stops at p = 50 kPa (half the lowest sigma3) or after 500,000 steps (the paper's
    "500,000 cycles").
  * friction: stages 1-2 frictionless (compact_mu = equilibrate_mu = 0), stages 3-4 at the test's
    mu (the paper: stage 3 "in various friction coefficients"). A deviation from Table 1's mu = 0.5
    in stages 1-2, stated because it is motivated by the paper's results: with mu = 0.5 from the
    start our assemblies begin the shear at critical-state density (1000 grains, 1 MPa: dilation
    at 18 % +0.3 / +1.1 / +1.5 %, phi_max 27.8 / 27.5 / 27.8 deg for high / medium / round), where
    the paper's 5.4-7.4 % dilation at every sigma3 is that of dense packings. Frictionless
    compaction is the usual way to a dense start (YADE's triaxial scripts). PREP_MU below; the
    literal reading is PREP_MU = None (cases/paper/README.md, "Friction in stages 1-2").
--tiny: 40 grains of a narrow grading (10-16 mm), coarse clumps (fidelity 0.05), 2 % axial strain, for CI.
--count N, --shear-strain E: other sizes (e.g. 200 grains, 5 % for a quick damping check).
--check: exit 1 when the files in --out differ from what would be written (CI keeps cases/paper
in step with this script).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

SERIES = ("high", "medium", "round")
PRESSURES_MPA = (0.1, 0.5, 1.0, 2.0, 4.0)
FRICTIONS = (0.0, 0.25, 0.75)  # 0.5 at 1 MPa is the p1 case
RHO = 2000.0                   # kg/m^3 (Table 1)
KN = KS = 2.45e9               # N/m (Table 1; per unit thickness, entered as is)
MU = 0.5                       # Table 1
PAPER_TO_PER_SECOND = 1000.0   # our rate [1/s] = paper's number x 1000
D_FOR_I = 0.023                # m: mean grain diameter used for the inertial-number check
COMPACT_P = 5e4                # Pa: end of stage 1 (half the lowest sigma3)
DAMPING = {"chosen": {"alpha": 5.0, "zeta": 0.01}, "alt": {"alpha": 0.01, "zeta": 0.05}}
PREP_MU = 0.0                  # friction in stages 1-2 (None: Table 1's mu, the literal reading)

# The model configuration (issue 19): outline library, circle decomposition, friction in stages 1-2.
# "previous" is the campaign of 2026-12-13 (cases/paper/results_2026-12-13.csv keeps its numbers);
# "chosen" is what the stated rule picked (cases/paper/README.md, "The configuration and how it was
# chosen"). Stages 3-4 always run at the test's mu.
CONFIGURATIONS = {
    "previous": {"library": "cases/shapes", "decomposition": "greedy", "fidelity": 0.02, "min_radius": 0.03,
                 "prep_mu": 0.0},
    "chosen": {"library": "cases/shapes", "decomposition": "corners", "fidelity": 0.02, "min_radius": 0.015,
               "prep_mu": 0.0},
    # The chosen model with one stated rule for the overlap limit at 2-4 MPa (cases/paper/README.md,
    # "The stiffness-level floor"): the stiffness level kappa = kn / sigma3 of a test never falls below
    # its value in the calibration cases (Table 1's kn at 1 MPa, 2450), kn = ks = max(2.45e9, 2450
    # sigma3). Cases at or below 1 MPa are the chosen configuration's, unchanged.
    "chosen_kappa": {"library": "cases/shapes", "decomposition": "corners", "fidelity": 0.02, "min_radius": 0.015,
                     "prep_mu": 0.0, "kappa_floor": KN / 1e6},
}
CONFIGURATION = "chosen"
# The rule's calibration set: the three 1 MPa, mu = 0.5 cases; every other case is a prediction.
CALIBRATION_CASES = ("high_p1", "medium_p1", "round_p1")


def pname(p: float) -> str:
    return f"{p:g}"


def shear_rate_for(p_mpa: float) -> float:
    paper = 0.0001 if p_mpa <= 0.1 else 0.0005
    return paper * PAPER_TO_PER_SECOND


def inertial(rate: float, p_pa: float, d: float = D_FOR_I) -> float:
    return rate * d * math.sqrt(RHO / p_pa)


def rel(path: str) -> str:
    return path.replace("\\", "/")


def header(title: str, tiny: bool, note: str = "") -> str:
    t = [f"# {title}",
         "# Generated by validation/campaign/make_cases.py (edit the script, not this file).",
         "# Seed paper, Table 1: kn = ks = 2.45e9 N/m, mu = 0.5, cohesion 0, rho = 2000 kg/m^3, damping \"5 & 0.01\"",
         "# read as global mass-proportional alpha = 5 1/s + contact dashpots at 0.01 of critical",
         "# (cases/paper/README.md; high_p1_damping_alt runs the other reading).",
         "# Rates: paper number x 1000 = 1/s (0.0005 -> 0.5 1/s; 0.0001 -> 0.1 1/s at 0.1 MPa; 0.005 -> 5 1/s)."]
    if tiny:
        t.append("# TINY configuration (CI): 40 grains, narrow grading, 2 % axial strain. Not the paper's campaign.")
    if note:
        t.append(f"# {note}")
    return "\n".join(t) + "\n"


def shape_keys(cfg: dict, tiny: bool) -> list[str]:
    """The [assembly] keys of the configuration's outlines and decomposition."""
    if tiny:
        return ["fidelity = 0.05              # tiny: coarser clumps (about 5 circles a grain) for speed",
                "min_radius = 0.08"]
    out = [] if cfg["library"] == "cases/shapes" else [f'shapes_dir = "{cfg["library"]}"']
    if cfg["decomposition"] != "greedy":
        out.append(f'decomposition = "{cfg["decomposition"]}"   # keeps the outlines\' roundness, angularity, convexity')
    out += [f"fidelity = {cfg['fidelity']:g}", f"min_radius = {cfg['min_radius']:g}"]
    return out


def assembly_table(series: str, assembly_csv: dict, tiny: bool, generate: bool, count: int, cfg: dict) -> str:
    if generate:
        lines = ["[assembly]", 'series = "high"']
        if tiny:
            lines += ["count = 40", "gsd = [[10.0, 0.0], [16.0, 100.0]]   # mm, % passing (tiny: narrow, so the cell",
                      "                                       # stays wider than 3 interaction ranges)",
                      "solid_fraction = 0.45"] + shape_keys(cfg, tiny)
        else:
            lines += [f"count = {count or 1000}                 # paper section 4: 1000",
                      "gsd = [[10.0, 0.0], [20.0, 40.0], [30.0, 75.0], [40.0, 100.0]]   # mm, % passing by mass (Fig. 5)",
                      "solid_fraction = 0.40        # loose; stage 1 compacts it"] + shape_keys(cfg, tiny)
        lines += ["seed = 1", 'boundary = "periodic"']
        return "\n".join(lines) + "\n"
    lines = ["[assembly]", f'series = "{series}"',
             f'from = "{assembly_csv["high"]}"   # same centroids, orientations and sizes as high',
             'overlap_rule = "expand"'] + shape_keys(cfg, tiny)
    return "\n".join(lines) + "\n"


def engines(mu: float, damping: dict, protocol: list[str], kn: float = KN) -> str:
    stiff = ([f"kn = {KN:g}              # N/m (Table 1)", f"ks = {KS:g}"] if kn == KN else
             [f"kn = {kn:g}              # N/m: Table 1's 2.45e9 raised by the stiffness-level floor kn >= 2450 sigma3",
              f"ks = {kn:g}"])
    out = ["[[engine]]", 'type = "verlet_collider"', "",
           "[[engine]]", 'type = "linear_spring"'] + stiff + [
           f"mu = {mu:g}", "",
           "[[engine]]", 'type = "contact_dashpot"     # the 0.01 of "5 & 0.01": fraction of critical damping',
           f"zeta_n = {damping['zeta']:g}", f"zeta_t = {damping['zeta']:g}", "",
           "[[engine]]", 'type = "biaxial_protocol"', 'boundary = "periodic"'] + protocol + [
           "",
           "[[engine]]", 'type = "global_damping"      # the 5 of "5 & 0.01": alpha in 1/s (mass-proportional)',
           f"alpha = {damping['alpha']:g}", "",
           "[[engine]]", 'type = "leapfrog"', "",
           "[[engine]]", 'type = "critical_timestep"', "safety = 0.5", "interval = 1000"]
    return "\n".join(out) + "\n"


def scene_table(name: str, steps: int, output_interval: int) -> str:
    return "\n".join(["[scene]", f'name = "{name}"', "seed = 1", f"density = {RHO:g}        # kg/m^3 (Table 1)",
                      f"steps = {steps}         # cap; the protocol stops the run",
                      f"output_interval = {output_interval}", "checkpoint_interval = 200000   # resumable (--resume)",
                      "", "[cell]", "periodic = true", ""]) + "\n"


def build(out: Path, results: str, tiny: bool, count: int = 0, strain: float = 0.0,
          configuration: str = CONFIGURATION) -> dict[str, str]:
    files: dict[str, str] = {}
    cfg = CONFIGURATIONS[configuration]
    prep_mu = cfg["prep_mu"]
    assembly_csv = {s: rel(f"{results}/assembly/{s}.csv") for s in SERIES}
    shear_strain = strain or (0.02 if tiny else 0.20)
    note = (f"SMALL configuration: {count or (40 if tiny else 1000)} grains, {100 * shear_strain:g} % axial strain. "
            "Not the paper's campaign.") if count or strain else ""
    compact_steps = 200000 if tiny else 500000
    manifest = {"tiny": tiny, "count": count or (40 if tiny else 1000), "results": results, "shear_strain": shear_strain, "cases": [], "preps": {},
                "assemblies": {}, "damping": DAMPING, "rate_mapping": f"1/s = paper x {PAPER_TO_PER_SECOND:g}",
                "d_for_inertial_number_m": D_FOR_I, "prep_mu": prep_mu,
                "configuration": dict(cfg, name=configuration), "calibration_cases": list(CALIBRATION_CASES),
                # What the report's shape table measures (`clump2d shapes decompose` with these).
                "shape_decompose": ({"library": "cases/shapes", "method": "greedy", "fidelity": 0.05, "min_radius": 0.08}
                                    if tiny else {"library": cfg["library"], "method": cfg["decomposition"],
                                                  "fidelity": cfg["fidelity"], "min_radius": cfg["min_radius"]})}
    for s in SERIES:
        gen = s == "high"
        name = f"assembly_{s}"
        files[name + ".toml"] = (header(f"Assembly of the {s}-angular series", tiny, note) +
                                 "# Built by: clump2d shapes assembly THIS --out <results>/assembly/" + s + ".csv --svg ...\n" +
                                 scene_table(name, 1, 100) + assembly_table(s, assembly_csv, tiny, gen, count, cfg) + "\n" +
                                 engines(MU, DAMPING["chosen"], ["sigma0 = 1e6"]))
        manifest["assemblies"][s] = {"scene": name + ".toml", "csv": assembly_csv[s], "generated": gen}
        # Stages 1-2 (and a token stage 3 at the compaction stress: the prep consolidates to 50 kPa
        # and shears 1e-6; the tests start from its state at the end of stage 2,
        # state_1_equilibrate.state). biaxial_protocol's end_stage = "equilibrate" now says this
        # directly; the campaign keeps the scenes it ran with (a new text is a new case hash, and the
        # workflow would run every preparation and test again).
        prep = f"{s}_prep"
        files[prep + ".toml"] = (header(f"Stages 1-2 (compact, equilibrate) of the {s}-angular series", tiny, note) +
                                 scene_table(prep, 5000000, 1000) +
                                 "\n".join(["[assembly]", f'file = "{assembly_csv[s]}"', ""]) + "\n" +
                                 engines(MU, DAMPING["chosen"], [
                                     f"compact_rate = {0.005 * PAPER_TO_PER_SECOND:g}     # 1/s (paper 0.005)",
                                     f"compact_steps = {compact_steps}   # paper: 500,000 cycles",
                                     f"compact_p = {COMPACT_P:g}          # Pa: half the lowest sigma3",
                                     "equilibrate_unbalanced = 0.01",
                                     # 10 x the damping time 1/alpha = 0.2 s at dt ~ 0.4 us: a jammed
                                     # packing reaches the criterion long before (the default 50,000
                                     # steps, 18 ms, ended some frictionless preparations on the cap).
                                     "equilibrate_steps = 5000000"] + (
                                     [] if prep_mu is None else [
                                     f"compact_mu = {prep_mu:g}             # stages 1-2 frictionless: a dense start (README)",
                                     f"equilibrate_mu = {prep_mu:g}"]) + [
                                     "allow_unjammed_equilibrium = true   # fast compaction unjams at rest; stage 3 closes it (README)",
                                     f"sigma0 = {COMPACT_P:g}             # token stage 3 at the compaction stress",
                                     "shear_rate = 0.05", "shear_strain = 1e-6"]))
        manifest["preps"][s] = {"scene": prep + ".toml", "state": "state_1_equilibrate.state"}

        def case(cname: str, p_mpa: float, mu: float, damping_key: str = "chosen", table: str = ""):
            rate = shear_rate_for(p_mpa)
            inum = inertial(rate, p_mpa * 1e6)
            assert inum < 1e-3, (cname, inum)
            title = f"{s}-angular series, sigma3 = {p_mpa:g} MPa, mu = {mu:g}" + (
                " (damping sensitivity: alpha = 0.01 1/s, zeta = 0.05)" if damping_key == "alt" else "")
            text = (header(title, tiny, note) +
                    f"# Run: clump2d run THIS --from {results}/runs/{s}_prep/state_1_equilibrate.state --out {results}/runs/{cname}\n"
                    f"# Shear rate {rate:g} 1/s: I = rate d sqrt(rho/sigma3) = {inum:.2g} for d = {D_FOR_I * 1000:g} mm.\n" +
                    scene_table(cname, 20000000, 1000 if not tiny else 500) +
                    "\n".join(["[assembly]", f'file = "{assembly_csv[s]}"   # grains replaced by the --from state', ""]) + "\n" +
                    engines(mu, DAMPING[damping_key], [
                        'start_stage = "consolidate"   # stages 1-2 are the prep run',
                        f"sigma0 = {p_mpa * 1e6:g}            # Pa",
                        "consolidate_tolerance = 0.01",
                        "consolidate_steps = 2000000",
                        f"shear_rate = {rate:g}          # 1/s (paper {rate / PAPER_TO_PER_SECOND:g})",
                        f"shear_strain = {shear_strain:g}"], kn=max(KN, cfg.get("kappa_floor", 0.0) * p_mpa * 1e6)))
            files[cname + ".toml"] = text
            role = ("sensitivity" if damping_key != "chosen" else
                    "calibration" if cname in CALIBRATION_CASES else "prediction")
            manifest["cases"].append({"name": cname, "series": s, "sigma3_MPa": p_mpa, "mu": mu, "damping": damping_key,
                                      "shear_rate_per_s": rate, "inertial_number_estimate": inum, "table": table,
                                      "prep": prep, "role": role})

        for p in PRESSURES_MPA:
            case(f"{s}_p{pname(p)}", p, MU, table="2,3" + (",4,5" if p == 1.0 else ""))
        for m in FRICTIONS:
            case(f"{s}_mu{m:g}", 1.0, m, table="4,5")
        if s == "high":
            case("high_p1_damping_alt", 1.0, MU, "alt", table="damping sensitivity")
    files["manifest.json"] = json.dumps(manifest, indent=2) + "\n"
    return files


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("cases/paper"))
    ap.add_argument("--results", default="runs/paper",
                    help="results directory the scene files point at (assemblies); relative = to the repository root")
    ap.add_argument("--tiny", action="store_true")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--count", type=int, default=0, help="grains per assembly (default 1000; tiny 40)")
    ap.add_argument("--shear-strain", type=float, default=0.0, help="axial strain of the shear stage (default 0.2; tiny 0.02)")
    ap.add_argument("--configuration", choices=sorted(CONFIGURATIONS), default=CONFIGURATION,
                    help=f"model configuration (default {CONFIGURATION}; 'previous' rewrites the 2026-12-13 campaign)")
    a = ap.parse_args(argv[1:])
    files = build(a.out, a.results, a.tiny, a.count, a.shear_strain, a.configuration)
    if a.check:
        bad = [n for n, t in files.items() if not (a.out / n).exists() or (a.out / n).read_text() != t]
        for n in bad:
            print(f"make_cases.py: {a.out / n} is out of date", file=sys.stderr)
        return 1 if bad else 0
    a.out.mkdir(parents=True, exist_ok=True)
    for n, t in files.items():
        # Unchanged files keep their time stamp, so the workflow redoes only the cases that changed.
        if (a.out / n).exists() and (a.out / n).read_text() == t:
            continue
        tmp = a.out / (n + ".tmp")
        tmp.write_text(t)
        tmp.replace(a.out / n)
    print(f"make_cases.py: wrote {len(files)} files into {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
