#!/usr/bin/env python3
"""The shape-effect sensitivity study (issue 19): which factors open the angular-round gap.

    python3 -m validation.shape_study.study run   --points base,densest --seeds 1-6 [--series disc,round,medium,high]
                                                  [--jobs 2] [--work runs/shape_study] [--clump2d build/bin/clump2d]
    python3 -m validation.shape_study.study table [--points ...] [--out docs/shape_study/table.md]
    python3 -m validation.shape_study.study list

A *point* is one model configuration (POINTS below): the base (today's campaign: greedy decomposition
at fidelity 0.02, stages 1-2 frictionless, consolidation and shear at mu = 0.5, damping alpha = 5 1/s
+ dashpots 0.01, periodic cell, 400 grains) with one or more factors changed. Every point is run on
the same seeds, and for every seed the four series share one loose assembly: the seed's high-angular
assembly (greedy, fidelity 0.02) gives centroids, orientations and sizes, and each series and
decomposition is put in its place (`from`, overlap_rule = "expand"; the paper's section 4). Discs are
the zero point: one disc of the grain's equivalent diameter.

The biaxial test is the paper's four stages in one run at sigma3 = 1 MPa, mu = 0.5, shear at 0.5 1/s
to 20 % (so that the dilation at 18 % exists). Each run is cached in WORK/out/<point>/<series>_s<seed>/;
a run whose summary says it is not valid (a stage that ended on a cap, a blow-up) is reported as
such and never averaged. The table gives, per point and series, mean +- standard error over seeds
of phi_max, dilation at 18 %, residual phi, solid fraction at shear start and CPU, and the paired
gaps high - round and medium - round (mean +- s.e. of the per-seed differences: the series of a seed
share their assembly, so the pairing removes the packing's share of the scatter).
"""
import argparse
import concurrent.futures
import csv
import fcntl
import functools
import json
import math
import os
import statistics
import subprocess
import sys
from pathlib import Path

from validation import clump2d_module  # the native result schema

ROOT = Path(__file__).resolve().parents[2]

# What each factor means in the scene. A point is BASE with some of these replaced.
BASE = {
    "grains": 400,
    "library": "cases/shapes",
    "decomposition": "greedy",   # greedy (today's area cover) | corners (corner-preserving)
    "fidelity": 0.02,            # Hausdorff bound / d_eq (greedy: everywhere; corners: the sides)
    "min_radius": 0.03,          # smallest circle / d_eq (the campaign's default)
    "prep_mu": (0.0, 0.0, None),  # friction in stages 1, 2, 3 (None: the test's mu)
    "compact_rate": 5.0,         # 1/s
    "damping": "chosen",         # chosen: alpha 5 1/s + zeta 0.01; alt: alpha 0.01 1/s + zeta 0.05
    "boundary": "periodic",      # periodic | circular
    "sigma3": 1e6,
    "mu": 0.5,
    "shear_rate": 0.5,
    "strain": 0.20,
    "kn": 2.45e9,                # N/m per unit thickness, kn = ks (Table 1); kappa = kn / sigma3
    "rolling": 0.0,              # rolling_resistance mu_r (0: none); the discs' stand-in for shape
    "servo": {},                 # extra biaxial_protocol servo keys (circular_servo_time, servo_max_rate)
    # Stage 1's end: "pressure" (compact_p = 50 kPa, each series at its own volume) or "high_volume"
    # (the equal-volume preparation: every series of the seed compacted to compact_volume = the
    # volume at which the seed's high series reaches compact_p, read from a reference run of its
    # stage 1; the paper's fixed strain, which made the high assembly first).
    "compact": "pressure",
}

POINTS = {
    "base": {},
    # Preparation.
    "densest": {"prep_mu": (0.0, 0.0, 0.0)},
    "literal": {"prep_mu": (None, None, None)},
    "slow_compaction": {"compact_rate": 0.5},
    # Damping reading.
    "damping_alt": {"damping": "alt"},
    # Boundary.
    "circular": {"boundary": "circular"},
    # The paper's own size: the 400-grain circle's measurement disc is 45 % of its area.
    "circular_n1000": {"boundary": "circular", "grains": 1000},
    # Consolidation without friction: whether the 400-grain circle's arch (hoop stress) is friction's.
    "circular_densest": {"boundary": "circular", "prep_mu": (0.0, 0.0, 0.0)},
    # The circle's lateral servo in shear: a bang-bang limit cycle at servo_max_rate (20 1/s, 40 times
    # the axial rate) in the high series. A slower response, or a limit of 4 times the axial rate (twice
    # the lateral rate of a quasi-static shear dilating at 20 degrees).
    "circular_slow_servo": {"boundary": "circular", "servo": {"circular_servo_time": 200.0}},
    "circular_rate_limit": {"boundary": "circular", "servo": {"servo_max_rate": 2.0}},
    "circular_rate_limit_n1000": {"boundary": "circular", "grains": 1000, "servo": {"servo_max_rate": 2.0}},
    "corners_circular": {"decomposition": "corners", "min_radius": 0.015, "boundary": "circular",
                         "servo": {"servo_max_rate": 2.0}},
    # The two largest levers together: the sharp outlines (sharp_r015) in the rate-limited circle.
    "sharp_circular": {"library": "cases/shapes_sharp", "decomposition": "corners", "min_radius": 0.015,
                       "boundary": "circular", "servo": {"servo_max_rate": 2.0}},
    # The hypothesis for that limit cycle: the circle's servo divides its gains by the response time in
    # steps N (~1e4), so its integral gain g^2/4 per step is N times the critically damped (g/N)^2/4.
    "circular_ki": {"boundary": "circular", "servo": {"servo_integral_gain": 1e-5}},
    # The circle with later servos (the same settings as circular_rate_limit, whose
    # servo_max_rate = 2.0 is now the circle's default; the binary is what differs):
    #  - critical: the consolidation's integral scaled to the response time, a build of 2026-12-18
    #    that was not committed (seed 1 at 1000 grains; running this point again gives the cascade);
    #  - cascade: the servo of protocols/circular_servo.hpp (inner loop on the boundary tractions,
    #    outer loop on the interior stress), state format 7.
    "circular_critical_n1000": {"boundary": "circular", "grains": 1000},
    "circular_cascade": {"boundary": "circular"},
    "circular_cascade_n1000": {"boundary": "circular", "grains": 1000},
    # Grain count.
    "n1000": {"grains": 1000},
    # Decomposition.
    "greedy_f0.005": {"fidelity": 0.005, "min_radius": 0.01},
    "corners": {"decomposition": "corners", "min_radius": 0.015},
    "corners_densest": {"decomposition": "corners", "min_radius": 0.015, "prep_mu": (0.0, 0.0, 0.0)},
    "corners_literal": {"decomposition": "corners", "min_radius": 0.015, "prep_mu": (None, None, None)},
    "corners_n1000": {"decomposition": "corners", "min_radius": 0.015, "grains": 1000},
    # The equal-volume preparation on the campaign's corners clumps (issue 35): the three series and
    # the discs of a seed start stage 2 at the high series' jamming volume at 50 kPa.
    "corners_equal_volume": {"decomposition": "corners", "min_radius": 0.015, "compact": "high_volume"},
    # The strength-density map (issue 35): the campaign's corners clumps prepared to a ladder of
    # densities by the friction of consolidation (stage 3; stages 1-2 frictionless), between
    # corners_densest (mu 0 in stages 1-3, the densest) and corners_literal (mu 0.5 in every stage,
    # the loosest); corners itself is the 0.5 rung. Friction in the isotropic compression is the
    # usual DEM way to set the density of one assembly without changing the test's contact law.
    "corners_cmu0.05": {"decomposition": "corners", "min_radius": 0.015, "prep_mu": (0.0, 0.0, 0.05)},
    "corners_cmu0.1": {"decomposition": "corners", "min_radius": 0.015, "prep_mu": (0.0, 0.0, 0.1)},
    "corners_cmu0.2": {"decomposition": "corners", "min_radius": 0.015, "prep_mu": (0.0, 0.0, 0.2)},
    # The stiffness-level axis (issue 35): kappa = kn / sigma3 at sigma3 = 1 MPa and the campaign's
    # preparation (corners), from 600 (Table 1's kn at 4 MPa) to 24,500 (ten times Table 1's kn);
    # corners itself is kappa = 2450. kn = ks throughout, as in Table 1.
    "corners_kappa600": {"decomposition": "corners", "min_radius": 0.015, "kn": 6.0e8},
    "corners_kappa8000": {"decomposition": "corners", "min_radius": 0.015, "kn": 8.0e9},
    "corners_kappa24500": {"decomposition": "corners", "min_radius": 0.015, "kn": 2.45e10},
    # Rolling resistance (rolling_resistance, LIGGGHTS epsd2: kr = ks R^2): can discs stand in for
    # the clumps' shape? Run on the disc series.
    "rolling_0": {"rolling": 0.0},      # the discs' zero point, run with the same template and binary
    "rolling_0.05": {"rolling": 0.05},
    "rolling_0.1": {"rolling": 0.1},
    "rolling_0.2": {"rolling": 0.2},
    "rolling_0.4": {"rolling": 0.4},
    # Outline angularity (the sharper library; corners decomposition keeps it).
    "sharp": {"library": "cases/shapes_sharp", "decomposition": "corners", "min_radius": 0.01},
    "sharp_densest": {"library": "cases/shapes_sharp", "decomposition": "corners", "min_radius": 0.01,
                      "prep_mu": (0.0, 0.0, 0.0)},
    "sharp_literal": {"library": "cases/shapes_sharp", "decomposition": "corners", "min_radius": 0.01,
                      "prep_mu": (None, None, None)},
    # The sharp library with the corners point's min radius (0.015 d_eq): only the outlines change
    # against "corners" (at 0.01 the corner circles' overlap reaches one radius at 1 MPa).
    "sharp_r015": {"library": "cases/shapes_sharp", "decomposition": "corners", "min_radius": 0.015},
    # Two levers together at 400 grains, paired with sharp_r015 and literal (same assemblies): do
    # the outlines' and the preparation's changes of the gap add?
    "sharp_r015_literal": {"library": "cases/shapes_sharp", "decomposition": "corners", "min_radius": 0.015,
                           "prep_mu": (None, None, None)},
    # Every lever that widened the gap, together, at the paper's size: the sharp outlines with the
    # corners decomposition (sharp_r015), friction in all three preparation stages (literal), and the
    # circular specimen with the cascade servo (circular_cascade_n1000). Whether they add up to 11 deg.
    "combined_n1000": {"library": "cases/shapes_sharp", "decomposition": "corners", "min_radius": 0.015,
                       "prep_mu": (None, None, None), "boundary": "circular", "grains": 1000},
    # The preparation's, the damping's and the outlines' levers, and the interaction of the first and
    # the last, at 1000 grains in the periodic cell, paired with n1000 (the same assemblies):
    # combined_n1000's high runs reach the overlap guard in the circle (docs/shape_study.md).
    "literal_n1000": {"prep_mu": (None, None, None), "grains": 1000},
    "damping_alt_n1000": {"damping": "alt", "grains": 1000},
    "sharp_r015_n1000": {"library": "cases/shapes_sharp", "decomposition": "corners", "min_radius": 0.015,
                         "grains": 1000},
    "sharp_r015_literal_n1000": {"library": "cases/shapes_sharp", "decomposition": "corners", "min_radius": 0.015,
                                 "prep_mu": (None, None, None), "grains": 1000},
}

SERIES = ["disc", "round", "medium", "high"]

ASSEMBLY = """[assembly]
series = "high"
count = {grains}
gsd = [[10.0, 0.0], [20.0, 40.0], [30.0, 75.0], [40.0, 100.0]]
solid_fraction = 0.40
seed = {seed}
{region}
"""

RUN = """[scene]
name = "{name}"
seed = {seed}
density = 2000
steps = 40000000
output_interval = 1000
[assembly]
{assembly}
{cell}
[[engine]]
type = "verlet_collider"
[[engine]]
type = "linear_spring"
kn = {kn}
ks = {kn}
mu = {mu}
[[engine]]
type = "contact_dashpot"
zeta_n = {zeta}
zeta_t = {zeta}
{rolling}[[engine]]
type = "biaxial_protocol"
boundary = "{boundary}"
compact_rate = {compact_rate}
compact_steps = {compact_steps}
compact_p = 50000
equilibrate_unbalanced = 0.01
equilibrate_steps = 2000000
sigma0 = {sigma3}
consolidate_tolerance = 0.01
consolidate_steps = 2000000
shear_rate = {shear_rate}
shear_strain = {strain}
{unjammed}
{stage_mu}
[[engine]]
type = "global_damping"
alpha = {alpha}
[[engine]]
type = "leapfrog"
[[engine]]
type = "critical_timestep"
safety = 0.5
interval = 1000
"""


_UNJAMMED = {}


def knows_unjammed(clump2d):
    """Whether this binary has allow_unjammed_equilibrium (builds before it ran every stage on)."""
    if clump2d not in _UNJAMMED:
        text = subprocess.run([clump2d, "help", "biaxial_protocol"], capture_output=True, text=True).stdout
        _UNJAMMED[clump2d] = "allow_unjammed_equilibrium" in text
    return _UNJAMMED[clump2d]


def config(point):
    if point not in POINTS:
        sys.exit(f"study: unknown point '{point}' (study.py list)")
    c = dict(BASE)
    c.update(POINTS[point])
    return c


def assembly_csv(work, c, seed):
    region = "circle" if c["boundary"] == "circular" else "box"
    return work / "assemblies" / f"n{c['grains']}_{region}_s{seed}.csv"


def make_assembly(clump2d, work, c, seed):
    """The seed's loose high-angular assembly (greedy 0.02): every point and series of the seed starts from it."""
    csv_path = assembly_csv(work, c, seed)
    if csv_path.exists():
        return
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    scene = csv_path.with_suffix(".toml")
    region = 'region = "circle"' if c["boundary"] == "circular" else ""
    scene.write_text(ASSEMBLY.format(grains=c["grains"], seed=seed, region=region))
    subprocess.run([clump2d, "shapes", "assembly", str(scene), "--out", str(csv_path)], check=True,
                   stdout=subprocess.DEVNULL)


def scene_text(work, point, c, series, seed, clump2d):
    src = assembly_csv(work, c, seed).resolve()
    lib = (ROOT / c["library"]).resolve()
    lines = [f'series = "{series}"', f'from = "{src}"', 'overlap_rule = "expand"', f'shapes_dir = "{lib}"']
    if series != "disc":
        lines += [f'decomposition = "{c["decomposition"]}"'] if c["decomposition"] != "greedy" else []
        lines += [f'fidelity = {c["fidelity"]}', f'min_radius = {c["min_radius"]}']
    mus = []
    for key, m in zip(("compact_mu", "equilibrate_mu", "consolidate_mu"), c["prep_mu"]):
        if m is not None:
            mus.append(f"{key} = {m}")
    mus += [f"{key} = {value}" for key, value in c["servo"].items()]
    zeta, alpha = (0.01, 5) if c["damping"] == "chosen" else (0.05, 0.01)
    cell = "" if c["boundary"] == "circular" else "[cell]\nperiodic = true"
    text = RUN.format(name=f"{point}_{series}_s{seed}", seed=seed, kn=f"{c['kn']:.2e}", assembly="\n".join(lines), cell=cell,
                      mu=c["mu"], zeta=zeta, alpha=alpha, boundary=c["boundary"], compact_rate=c["compact_rate"],
                      # The compaction cap scales with its duration: 2 M steps at 5 1/s (a loose sharp
                      # start needs about 1 M), 20 M at 0.5 1/s.
                      compact_steps=int(round(2e6 * 5.0 / c["compact_rate"])),
                      sigma3=c["sigma3"], shear_rate=c["shear_rate"], strain=c["strain"], stage_mu="\n".join(mus),
                      rolling=(f'[[engine]]\ntype = "rolling_resistance"\nmu_r = {c["rolling"]}\n' if c["rolling"] > 0 else ""),
                      # The fast compaction may unjam at zero strain rate; stage 3 closes the packing.
                      unjammed="allow_unjammed_equilibrium = true" if knows_unjammed(clump2d) else "")
    if c.get("compact_volume"):
        text = text.replace("compact_p = 50000\n", f"compact_volume = {c['compact_volume']!r}\n")
    return text


def reference_volume(clump2d, work, point, c, seed):
    """The cell area (m^2) at which the seed's high series ends stage 1 on compact_p: a run of stage 1
    alone (end_stage = "compact"), cached in WORK/out/<point>/_reference_high_s<seed>."""
    out = work / "out" / point / f"_reference_high_s{seed}"
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out.parent / f".{out.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # the series of a seed wait for one reference run
        if not (out / "summary.json").exists():
            ref = dict(c, compact="pressure")
            text = scene_text(work, point, ref, "high", seed, clump2d)
            text = text.replace('type = "biaxial_protocol"\n', 'type = "biaxial_protocol"\nend_stage = "compact"\n', 1)
            scene = work / "scenes" / point / f"_reference_high_s{seed}.toml"
            scene.parent.mkdir(parents=True, exist_ok=True)
            scene.write_text(text)
            subprocess.run(["nice", "-n", "10", clump2d, "run", str(scene), "--out", str(out), "--quiet"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        s = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else {}
    stage = (s.get("stages") or [{}])[0]
    if not s.get("valid") or stage.get("volume_end_m2") is None:
        raise SystemExit(f"study: the reference run {out} did not end stage 1 on compact_p (see its summary.json)")
    return stage["volume_end_m2"]


def run_dir(work, point, series, seed):
    return work / "out" / point / f"{series}_s{seed}"


def run_case(clump2d, work, point, series, seed):
    """One run, cached. An invalid run is done again when its scene text changed (a new template:
    e.g. the longer equilibration cap, which leaves every run that ended on its criterion as it
    was, so valid runs are kept)."""
    out = run_dir(work, point, series, seed)
    # Two study processes must not run the same case into one directory (the second one's start
    # removes the first one's partial series, and neither leaves a result): the lock is held for
    # the run and dropped when this process ends, however it ends.
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out.parent / f".{out.name}.lock", "w") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            print(f"study: {point}/{series}_s{seed} is being run by another study process; left to it", file=sys.stderr)
            return
        run_locked(clump2d, work, point, series, seed, out)


def run_locked(clump2d, work, point, series, seed, out):
    c = config(point)
    if c["compact"] == "high_volume":
        c["compact_volume"] = reference_volume(clump2d, work, point, c, seed)
    scene = work / "scenes" / point / f"{series}_s{seed}.toml"
    text = scene_text(work, point, c, series, seed, clump2d)
    if (out / "summary.json").exists() or (out / "failure.json").exists():
        old = read(work, point, series, seed)
        if old["valid"] or (scene.exists() and scene.read_text() == text):
            return
    scene.parent.mkdir(parents=True, exist_ok=True)
    scene.write_text(text)
    log = work / "logs" / point / f"{series}_s{seed}.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    with open(log, "w") as f:
        rc = subprocess.run(["nice", "-n", "10", clump2d, "run", str(scene), "--out", str(out), "--quiet"],
                            stdout=f, stderr=subprocess.STDOUT).returncode
    if rc != 0:
        print(f"study: {point}/{series}_s{seed} exited {rc} (log {log})", file=sys.stderr)


def shear_start_solid_fraction(out):
    with open(out / "series.csv") as f:
        for row in csv.DictReader(f):
            if row["stage"] == "shear":
                return float(row["solid_fraction"])
    return float("nan")


# table() and changes() read the same runs: cached, from table()'s start (runs done before it in the
# same process must not be read from the cache).
@functools.lru_cache(maxsize=None)
def read(work, point, series, seed):
    out = run_dir(work, point, series, seed)
    if not (out / "summary.json").exists():
        # A run that stopped on a numerical failure (exit 3) writes failure.json and no result: it
        # is listed with the invalid runs, not left out unseen.
        if (out / "failure.json").exists():
            reason = json.loads((out / "failure.json").read_text()).get("reason", "numerical failure")
            return {"valid": False, "spike_only": False, "reasons": [f"no result (exit 3): {reason}"]}
        return None
    s = json.loads((out / "summary.json").read_text())
    t = json.loads((out / "timing.json").read_text()) if (out / "timing.json").exists() else {}
    # Binaries before "valid" existed: a stage that ended on a step cap is not a result either.
    capped = [st["name"] for st in s.get("stages", []) if "step cap" in st.get("end_reason", "")]
    valid = s.get("valid", True) and s.get("phi_max_deg") is not None and not capped
    if capped and not s.get("invalid_reasons"):
        s["invalid_reasons"] = [f"stage {', '.join(capped)} ended on its step cap"]
    # Binaries before the smoothed peak: the native runner's spike check, on the series it wrote.
    if valid and "phi_max_smoothed_deg" not in s and (out / "series.csv").exists():
        with (out / "series.csv").open() as f:
            m = clump2d_module.shear_results(list(csv.DictReader(f)))
        s["phi_max_smoothed_deg"] = m.get("phi_max_smoothed_deg")
        if m.get("valid") is False:
            valid = False
            s["invalid_reasons"] = m["invalid_reasons"]
    # Binaries before the lateral-stress criterion: the native protocol's check, on the servo record
    # the summary has.
    if not any("lateral stress" in r for r in s.get("invalid_reasons") or []):
        clump2d_module.mark_lateral_stress(s, s.get("servo_mean_rel_error_shear"), s.get("servo_max_rel_error_shear"))
        valid = valid and s.get("valid", True)
    # Invalid only because its peak is a spike: the smoothed peak is still the curve's.
    spike_only = not valid and bool(s.get("invalid_reasons")) and all(
        r.startswith("the peak is a spike") for r in s["invalid_reasons"]) and not capped
    d18 = s.get("dilation_at_18")
    return {"valid": valid, "reasons": s.get("invalid_reasons", []), "phi": s.get("phi_max_deg"),
            "phi_smoothed": s.get("phi_max_smoothed_deg"), "spike_only": spike_only,
            "d18": 100.0 * d18 if d18 is not None else float("nan"), "residual": s.get("phi_residual_deg"),
            "sf": shear_start_solid_fraction(out), "cpu": t.get("cpu_time_s", float("nan")),
            "circles": s["elements"] / s["grains"]}


def mean_se(values):
    v = [x for x in values if x is not None and not math.isnan(x)]
    if not v:
        return float("nan"), float("nan"), 0
    if len(v) == 1:
        return v[0], float("nan"), 1
    return statistics.mean(v), statistics.stdev(v) / math.sqrt(len(v)), len(v)


def fmt(m, se, digits=1):
    if math.isnan(m):
        return "–"
    return f"{m:.{digits}f}" if math.isnan(se) else f"{m:.{digits}f} ± {se:.{digits}f}"


def table(work, points, seeds):
    read.cache_clear()
    # φ_max smoothed: the peak of the 0.5 %-of-strain mean (result schema), over the valid runs and
    # those invalid only because their peak is a spike.
    head = ("| point | series | n | circles/grain | φ_max (°) | φ_max smoothed (°) [n] | dilation at 18 % (%) "
            "| residual φ (°) | solid fraction at shear start | CPU s/run |")
    lines = [head, "|" + "---|" * 10]
    gaps = ["| point | high − round φ_max (°) | high − round smoothed [seeds] | medium − round φ_max (°) "
            "| high − disc φ_max (°) | high − round dilation (%) | seeds paired |", "|---|---|---|---|---|---|---|"]
    invalid = []
    for point in points:
        runs, smooth = {}, {}
        for series in SERIES:
            for seed in seeds:
                r = read(work, point, series, seed)
                if r is None:
                    continue
                if r["valid"] or r["spike_only"]:
                    smooth[(series, seed)] = r
                if not r["valid"]:
                    invalid.append(f"- {point}/{series}_s{seed}: {'; '.join(r['reasons']) or 'invalid'}")
                    continue
                runs[(series, seed)] = r
        for series in SERIES:
            rs = [runs[(series, s)] for s in seeds if (series, s) in runs]
            ss = [smooth[(series, s)] for s in seeds if (series, s) in smooth]
            if not ss:
                continue
            cells = [mean_se([r[k] for r in rs]) for k in ("phi", "d18", "residual", "sf", "cpu")]
            sm = mean_se([r["phi_smoothed"] for r in ss])
            circles = statistics.mean(r["circles"] for r in ss)
            lines.append(f"| {point} | {series} | {len(rs)} | {circles:.1f} | {fmt(*cells[0][:2])} | {fmt(*sm[:2])} [{sm[2]}] "
                         f"| {fmt(*cells[1][:2], 2)} | {fmt(*cells[2][:2])} | {fmt(*cells[3][:2], 3)} "
                         f"| {cells[4][0]:.0f} |" if rs else
                         f"| {point} | {series} | 0 | {circles:.1f} | – | {fmt(*sm[:2])} [{sm[2]}] | – | – | – | – |")

        def paired(a, b, key, pool=runs):
            d = [pool[(a, s)][key] - pool[(b, s)][key] for s in seeds if (a, s) in pool and (b, s) in pool]
            m, se, n = mean_se(d)
            return fmt(m, se, 2 if key == "d18" else 1), n
        hr, n = paired("high", "round", "phi")
        hrs, ns = paired("high", "round", "phi_smoothed", smooth)
        mr, _ = paired("medium", "round", "phi")
        hd, _ = paired("high", "disc", "phi")
        hrd, _ = paired("high", "round", "d18")
        gaps.append(f"| {point} | {hr} | {hrs} [{ns}] | {mr} | {hd} | {hrd} | {n} |")
    text = "\n".join(lines) + "\n\nPaired gaps (per-seed differences, mean ± s.e.):\n\n" + "\n".join(gaps) + "\n"
    if invalid:
        text += "\nInvalid runs (not averaged):\n" + "\n".join(invalid) + "\n"
    return text


def changes(work, points, seeds, against):
    """Each point's change from `against`: of high and round phi_max and of the high - round gap.
    Paired per seed (mean +- s.e. of the per-seed differences) when both points start from the same
    assemblies; otherwise (another grain count or region) the difference of the means, with the
    standard errors added in quadrature."""
    def values(point):
        out = {}
        for seed in seeds:
            rs = {s: read(work, point, s, seed) for s in ("high", "round")}
            out[seed] = {s: (r["phi"] if r and r["valid"] else None) for s, r in rs.items()}
            h, r = out[seed]["high"], out[seed]["round"]
            out[seed]["gap"] = h - r if h is not None and r is not None else None
            # The smoothed peaks, of the valid runs and those invalid only by a spike (as in the table).
            sm = [x["phi_smoothed"] if x and (x["valid"] or x["spike_only"]) else None for x in (rs["high"], rs["round"])]
            out[seed]["gap_smoothed"] = sm[0] - sm[1] if None not in sm else None
        return out
    base = values(against)
    lines = [f"| point | change of high φ_max (°) | of round φ_max (°) | of high − round (°) | of high − round, "
             f"smoothed peaks (°) | against {against} |", "|---|---|---|---|---|---|"]
    for point in points:
        if point == against:
            continue
        v = values(point)
        same = all(assembly_csv(work, config(point), s) == assembly_csv(work, config(against), s) for s in seeds)
        cells = []
        for key in ("high", "round", "gap", "gap_smoothed"):
            if same:
                d = [v[s][key] - base[s][key] for s in seeds if v[s][key] is not None and base[s][key] is not None]
                m, se, n = mean_se(d)
            else:
                (ma, sa, na), (mb, sb, nb) = (mean_se([x[s][key] for s in seeds]) for x in (v, base))
                m, n = ma - mb, min(na, nb)
                se = math.sqrt(sa * sa + sb * sb) if na > 1 and nb > 1 else float("nan")
            cells.append(f"{fmt(m, se)} [{n}]")
        lines.append(f"| {point} | {' | '.join(cells)} | {'paired by seed' if same else 'other assemblies: difference of means'} |")
    return "\n".join(lines) + "\n"


def parse_seeds(text):
    out = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-")
            out += list(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("command", choices=["run", "table", "list"])
    ap.add_argument("--clump2d", default=str(ROOT / "build/bin/clump2d"))
    ap.add_argument("--work", default=str(ROOT / "runs/shape_study"))
    ap.add_argument("--points", default="base")
    ap.add_argument("--series", default=",".join(SERIES))
    ap.add_argument("--seeds", default="1-6")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--out", help="table: also write it to this file")
    ap.add_argument("--against", help="table: also each point's change from this point (paired by seed where the "
                                      "assemblies are the same)")
    a = ap.parse_args()
    if a.command == "list":
        for name, over in POINTS.items():
            print(f"{name}: {over or '(the base)'}")
        return
    work = Path(a.work)
    points = a.points.split(",")
    seeds = parse_seeds(a.seeds)
    series_list = a.series.split(",")
    for s in series_list:
        if s not in SERIES:
            sys.exit(f"study: unknown series '{s}' ({', '.join(SERIES)})")
    if a.command == "run":
        for p in points:
            for sd in seeds:
                make_assembly(a.clump2d, work, config(p), sd)
        cases = [(p, s, sd) for p in points for sd in seeds for s in series_list]
        with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
            for fut in [pool.submit(run_case, a.clump2d, work, p, s, sd) for p, s, sd in cases]:
                fut.result()
    text = table(work, points, seeds)
    if a.against:
        text += f"\nChanges from {a.against} (mean ± s.e.; [seeds]):\n\n" + changes(work, points, seeds, a.against)
    print(text)
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(text)


if __name__ == "__main__":
    main()
