#!/usr/bin/python3.11
"""Run a clump2d scene in LIGGGHTS 3.8 and write the native run's outputs (series.csv, summary.json)
plus grains.csv (per-grain trajectories) into --out.

The scene is not re-interpreted here: `clump2d export` dumps it as the native engine builds it
(exact disc-union masses, inertias and centroids, elements, cell, walls, engine parameters), and
this script maps that onto LIGGGHTS. LIGGGHTS is run as a separate process (GPL; never linked).

Setups (labelled in summary.json "liggghts_setup"):
  a  true 2-D: `dimension 2`, atom_style hybrid granular molecular, one `fix rigid molecule` body
     per grain with mass/centroid/inertia from an infile; periodic cell -> periodic box with
     `fix deform ... remap x` (the biaxial servo re-issues it every `servo_interval` steps);
     open domain -> shrink-wrapped box. The primary comparison.
  b  quasi-2-D multisphere (see validation/README.md, LIGGGHTS section): one layer of spheres,
     `fix multisphere`, z translation and x/y rotation off, in a box of mesh walls with servo.

Mapping details and known differences are in validation/README.md (LIGGGHTS section).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from validation import split_route
from validation.liggghts import multisphere_setup
from validation.liggghts.liggghts_outputs import rot, write_outputs
from validation.liggghts.mapping import MappingError, law_lines, map_contact_history, map_engines

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent

# Radius of the companion atom that makes a one-element grain a valid fix rigid body (fix rigid
# needs >= 2 atoms per body), relative to the element radius. It sits inside the element at half
# its radius from the centre, so it touches nothing unless an overlap exceeds half a radius.
PHANTOM_RADIUS = 1e-4
PHANTOM_OFFSET = 0.5


def find_clump2d(explicit: str | None) -> str:
    for cand in ([explicit] if explicit else []) + [os.environ.get("CLUMP2D_BIN", "")] + [
            str(REPO / d / "bin" / "clump2d") for d in ("build", "build-lig", "build-release")]:
        if cand and Path(cand).is_file() and os.access(cand, os.X_OK):
            return cand
    found = shutil.which("clump2d")
    if found:
        return found
    raise MappingError("clump2d binary not found: give --clump2d or set CLUMP2D_BIN")


def export_scene(clump2d: str, scene: Path, from_state: str | None, out: Path) -> dict:
    cmd = [clump2d, "export", str(scene), "--out", str(out)]
    if from_state:
        cmd += ["--from", from_state]
    subprocess.run(cmd, check=True)
    return json.loads(out.read_text())


# --------------------------------------------------------------------------------------------
# Setup (a): true 2-D with fix rigid
# --------------------------------------------------------------------------------------------

def body_atoms(g: dict) -> list[tuple[float, float, float, float, float]]:
    """Atoms of one grain: (world x, world y, radius, body ox, body oy); a phantom for one element."""
    atoms = [tuple(e) for e in g["elements"]]
    if len(atoms) == 1:
        wx, wy, r, ox, oy = atoms[0]
        pox, poy = ox + PHANTOM_OFFSET * r, oy
        px, py = rot(g["theta"], pox, poy)
        atoms.append((g["x"] + px, g["y"] + py, PHANTOM_RADIUS * r, pox, poy))
    return atoms


def write_2d_inputs(ex: dict, m: dict, work: Path, args) -> dict:
    periodic, box, zhalf = domain_box(ex)
    atom_of_grain = write_bodies(ex, work, periodic, box, zhalf)
    law = m["law"]
    steps = int(ex["steps"]) if args.steps is None else args.steps
    lines = input_lines(ex, m, args, periodic, steps)
    proto = m["protocol"]
    layout = {"atom_of_grain": atom_of_grain, "periodic": periodic, "steps": steps, "box": box}
    if proto is not None and law.get("model") == "hertz":
        raise MappingError("the biaxial servo mapping sizes its steps on constant kn, kt: liggghts_hertz is mapped "
                           "for particle-level scenes only")
    if proto is not None:
        if not periodic or proto["boundary"] != "periodic":
            raise MappingError("setup a maps the periodic biaxial protocol; a wall box is setup b")
        n = args.servo_interval
        # The servo reads the mean of the stress sampled every `servo_sample` steps of its interval
        # (each Love-stress evaluation costs ~3 x n_bodies fix rigid array terms: at every step it
        # doubled the run time of the assembly shear).
        k = max(1, min(n, args.servo_sample))
        if n % k:
            raise MappingError("--servo-sample %d must divide --servo-interval %d" % (k, n))
        lines += ["fix avs all ave/time %d %d %d %s" % (k, n // k, n, STRESS_VALUES),
                  "variable sxx equal f_avs[1]", "variable syy equal f_avs[2]", "variable sxy equal f_avs[3]",
                  "fix servo all print %d \"SERVO ${st} ${sxx} ${syy} ${sxy} ${lx} ${ly}\" screen yes" % n]
        (work / "in.header").write_text("\n".join(lines) + "\n")
        layout["servo"] = {"interval": n, "E": affine_stiffness(ex, law), "proto": proto}
    else:
        lines += ["run %d" % steps]
        (work / "in.liggghts").write_text("\n".join(lines) + "\n")
    return layout




def domain_box(ex: dict) -> tuple:
    """Periodic or not, the LIGGGHTS box (xlo, xhi, ylo, yhi; m) and its z half-height."""
    grains = ex["grains"]
    cell = ex["cell"]
    periodic = cell["periodic"]
    if periodic:
        h = cell["h"]
        if abs(h[0][1]) > 0 or abs(h[1][0]) > 0:
            raise MappingError("sheared (non-rectangular) periodic cells are not mapped")
        lx, ly = h[0][0], h[1][1]
        box = (0.0, lx, 0.0, ly)
    else:
        xs = [a[0] for g in grains for a in body_atoms(g)]
        ys = [a[1] for g in grains for a in body_atoms(g)]
        pad = 4 * max(a[2] for g in grains for a in body_atoms(g))
        box = (min(xs) - pad, max(xs) + pad, min(ys) - pad, max(ys) + pad)
    rmax = max(e[2] for g in grains for e in g["elements"])
    return periodic, box, 2 * rmax


def write_bodies(ex: dict, work: Path, periodic: bool, box: tuple, zhalf: float) -> list:
    """data.clumps (atoms and velocities) and rigid.infile (the bodies); the atoms of each grain."""
    grains = ex["grains"]
    atoms, vels, infile = [], [], []
    atom_of_grain = []  # first atom id and the body offsets used for the reconstruction
    aid = 0
    for gi, g in enumerate(grains):
        ba = body_atoms(g)
        n = len(ba)
        mass, inertia = g["mass"], g["inertia"]
        # Translation: fix rigid sets vcm = sum(m_i v_i) / M with the atom masses; every atom gets
        # mass M (so a ghost atom's pair_gran fallback mass is the body mass too, see README), so
        # v_i = V / n. Rotation: angmom = sum m_i d_i x v_i + sum 0.4 m_i r_i^2 w_i; a uniform atom
        # spin w makes it J omega.
        vx, vy, om = g["vx"], g["vy"], g["omega"]
        if periodic:
            # Grains store fluctuation velocities; LIGGGHTS atoms (remap x) do too.
            pass
        dbar_x = sum(a[0] for a in ba) / n - g["x"]
        dbar_y = sum(a[1] for a in ba) / n - g["y"]
        sr2 = sum(a[2] ** 2 for a in ba)
        w = (inertia * om - mass * (dbar_x * vy - dbar_y * vx)) / (0.4 * mass * sr2)
        first = aid + 1
        for (x, y, r, ox, oy) in ba:
            aid += 1
            # Every atom weighs its body's mass M (pair_gran's m_eff of a ghost atom falls back to the
            # atom mass, README): right for the dashpot, n times too heavy for fix rigid's constraint
            # virial, which is why the stress is built from the pair virial (stress_lines).
            rho = mass / (4.0 / 3.0 * math.pi * r ** 3)
            ix = iy = 0
            if periodic:
                # Wrap each atom into the box with image flags so the body unwraps whole.
                ix = math.floor((x - box[0]) / (box[1] - box[0]))
                iy = math.floor((y - box[2]) / (box[3] - box[2]))
                x -= ix * (box[1] - box[0])
                y -= iy * (box[3] - box[2])
            atoms.append("%d 1 %.17g %.17g 0 %.17g %.17g %d %d %d 0" % (aid, x, y, 2 * r, rho, gi + 1, ix, iy))
            vels.append("%d %.17g %.17g 0 0 0 %.17g" % (aid, vx / n, vy / n, w))
        # Inertia tensor of a lamina: Izz = J, Ixx + Iyy = J (the in-plane split does not enter 2-D).
        infile.append("%d %.17g %.17g %.17g 0 %.17g %.17g %.17g 0 0 0" %
                      (gi + 1, mass, g["x"], g["y"], 0.5 * inertia, 0.5 * inertia, inertia))
        atom_of_grain.append({"first": first, "count": n,
                              "offsets": [(a[3], a[4]) for a in ba]})

    data = ["LIGGGHTS data written by validation/liggghts/run_case.py (setup a) from %s" % ex["scene_file"], "",
            "%d atoms" % aid, "1 atom types", "",
            "%.17g %.17g xlo xhi" % (box[0], box[1]), "%.17g %.17g ylo yhi" % (box[2], box[3]),
            "%.17g %.17g zlo zhi" % (-zhalf, zhalf), "", "Atoms", ""] + atoms + ["", "Velocities", ""] + vels + [""]
    (work / "data.clumps").write_text("\n".join(data))
    (work / "rigid.infile").write_text("# mass xcm ycm zcm ixx iyy izz ixy ixz iyz (kg/m, m, kg m)\n%d\n%s\n" %
                                       (len(infile), "\n".join(infile)))
    return atom_of_grain


def input_lines(ex: dict, m: dict, args, periodic: bool, steps: int) -> list:
    """The input script up to the run: the law, fix rigid, the stress and the outputs."""
    grains = ex["grains"]
    law = m["law"]
    out_every = int(ex["output_interval"])
    bnd = "p p p" if periodic else "m m p"
    blocked_lines = []
    for gi, g in enumerate(grains):
        b = int(g["blocked"])
        if b:
            blocked_lines.append("force %d %s %s off torque %d off off %s" % (
                gi + 1, "off" if b & 1 else "on", "off" if b & 2 else "on", gi + 1, "off" if b & 4 else "on"))
    dump_fmt = "%d %d " + " ".join(["%.17g"] * 5)
    lines = [
        "# LIGGGHTS 3.8 input written by validation/liggghts/run_case.py, setup (a) true 2-D fix rigid",
        "# scene %s (sha256 %s)" % (ex["scene_file"], ex["case_sha256"]),
        "units si", "dimension 2", "atom_style hybrid granular molecular", "atom_modify map array",
        "boundary %s" % bnd, "newton off", "communicate single vel yes",
        "read_data data.clumps",
        "neighbor %.17g bin" % m["skin"], "neigh_modify delay 0 exclude molecule all",
    ] + law_lines(law) + [
        "pair_coeff * *",
        "timestep %.17g" % ex["dt"],
        "fix integ all rigid molecule infile rigid.infile force * on on off torque * off off on %s" %
        " ".join(blocked_lines),
    ] + stress_lines(len(grains), args.stress) + [
        # Series rows: the stress at the output step (--stress-average k: the mean of the last k steps).
        "fix avg all ave/time 1 %d %d %s" % (args.stress_average, out_every, STRESS_VALUES),
        "variable st equal step", "variable pxx equal f_avg[1]", "variable pyy equal f_avg[2]",
        "variable pxy equal f_avg[3]", "variable lx equal lx", "variable ly equal ly",
        "fix series all print %d \"${st} ${pxx} ${pyy} ${pxy} ${lx} ${ly}\" file series_raw.txt screen no" %
        out_every,
        "dump grains all custom %d dump.atoms id mol xu yu vx vy omegaz" % out_every,
        "dump_modify grains sort id format \"%s\"" % dump_fmt,
        "thermo %d" % max(out_every, steps // 20 or 1),
        "thermo_style custom step atoms ke cpu",
    ]
    return lines


# The stress LIGGGHTS reports to the series and the servo: xx, yy, xy (Pa), variables of stress_lines.
STRESS_VALUES = "v_sig_xx v_sig_yy v_sig_xy"


def stress_lines(nbodies: int, kind: str) -> list[str]:
    """LIGGGHTS commands defining v_sig_xx, v_sig_yy, v_sig_xy.

    "love" (default): the native stress, the Love sum over contacts with branch vectors between
    clump centroids, sigma = pair - (1/A) sum_i d_i (x) f_i: the pair virial of pair_gran (branch
    vectors between atom centres) less each atom's pair force f_i times its offset d_i from its body
    centroid, with sum_i d_i (x) f_i = sum_i x_i (x) f_i - sum_b X_b (x) F_b (x_i unwrapped atom
    positions; X_b, F_b = fix rigid's xcm and fcm, the force summed over the body's atoms; an atom's
    unwrapped position is its body's stored xcm plus d_i, so the two sums regroup exactly).
    "virial": compute pressure virial (pair + fix rigid's constraint virial). That equals the Love
    stress only in static equilibrium here: its constraint force m_i dv_i/dt - f_i uses the atom
    mass, which this mapping sets to the *body* mass (for pair_gran's m_eff, see write_2d_inputs), so
    the inertial part is n_atoms times too large and, dotted into unwrapped positions, adds a term
    that follows the bodies' accelerations. Measured from the assembly state: a lateral compression
    of 3e-4 in 10 steps moves the Love stress by +56 kPa at once and for good; this virial first
    drops by 91 kPa, then swings between -40 and +120 kPa for 600 steps (the servo reading it went
    unstable in a post-peak collapse; validation/README.md)."""
    if kind == "virial":
        return ["compute pr all pressure thermo_temp virial", "variable sig_xx equal c_pr[1]",
                "variable sig_yy equal c_pr[2]", "variable sig_xy equal c_pr[4]"]
    lines = ["compute pvir all pressure thermo_temp pair", "compute xu all property/atom xu yu",
             "variable wxx atom c_xu[1]*fx", "variable wyy atom c_xu[2]*fy", "variable wxy atom c_xu[1]*fy",
             "compute wsum all reduce sum v_wxx v_wyy v_wxy"]
    # sum_b X_b (x) F_b over the bodies: fix rigid's array f_integ[b][j], xcm j = 1, 2, fcm j = 7, 8;
    # in chunks of 25 terms (one formula per variable).
    for name, f, x in (("bxx", 7, 1), ("byy", 8, 2), ("bxy", 8, 1)):
        parts = []
        for c in range(0, nbodies, 25):
            terms = ["f_integ[%d][%d]*f_integ[%d][%d]" % (b, x, b, f) for b in range(c + 1, min(nbodies, c + 25) + 1)]
            lines.append("variable %s%d equal %s" % (name, c // 25, "+".join(terms)))
            parts.append("v_%s%d" % (name, c // 25))
        lines.append("variable %s equal %s" % (name, "+".join(parts)))
    return lines + ["variable sig_xx equal c_pvir[1]-(c_wsum[1]-v_bxx)/(lx*ly)",
                    "variable sig_yy equal c_pvir[2]-(c_wsum[2]-v_byy)/(lx*ly)",
                    "variable sig_xy equal c_pvir[4]-(c_wsum[3]-v_bxy)/(lx*ly)"]


def route_command(args) -> list[str]:
    """This route as a command with the mapping options given (validation/split_route.py prints and runs it)."""
    return ([str(HERE / "run_case")] + (["--setup", args.setup] if args.setup != "a" else []) +
            (["--approximate"] if args.approximate else []) + (["--clump2d", args.clump2d] if args.clump2d else []))


def map_stage(m: dict, stage: str | None) -> None:
    """--stage shear: map the scene's shear stage whatever its start_stage (from a consolidated state)."""
    if stage and m["protocol"] is not None and m["protocol"]["start_stage"] != stage:
        m["notes"].append("--stage shear: the scene's shear stage (start_stage = \"%s\" in the file) from the state "
                          "given" % m["protocol"]["start_stage"])
        m["protocol"]["start_stage"] = stage


def affine_stiffness(ex: dict, law: dict) -> tuple[float, float]:
    """dsigma/deps of the Love stress at fixed grain positions (biaxial_measure.cpp servo_stiffness), Pa,
    from the touching pairs of the starting state."""
    els = [(gi, e) for gi, g in enumerate(ex["grains"]) for e in g["elements"]]
    h = ex["cell"]["h"]
    area = h[0][0] * h[1][1] - h[0][1] * h[1][0]
    exx = eyy = 0.0
    for a, b, ix, iy, *_ in ex["touching_pairs"]:
        ga, ea = els[a]
        gb, eb = els[b]
        imx, imy = h[0][0] * ix + h[0][1] * iy, h[1][0] * ix + h[1][1] * iy
        sx, sy = eb[0] + imx - ea[0], eb[1] + imy - ea[1]
        d = math.hypot(sx, sy)
        nx, ny = sx / d, sy / d
        g_a, g_b = ex["grains"][ga], ex["grains"][gb]
        lx, ly = g_b["x"] + imx - g_a["x"], g_b["y"] + imy - g_a["y"]
        exx += (law["kn"] * nx * nx + law["kt"] * ny * ny) * lx * lx
        eyy += (law["kn"] * ny * ny + law["kt"] * nx * nx) * ly * ly
    return exx / area, eyy / area


def run_servo(work: Path, binary: str, ex: dict, layout: dict, args) -> tuple[float, dict]:
    """Drives LIGGGHTS through its standard input: every `interval` steps it prints the Love stress
    (compute pressure virial), and this loop re-issues fix deform with the axial rate and the lateral
    rate of a PI servo (the native StressServo's formula applied per interval instead of per step)."""
    sv = layout["servo"]
    proto = sv["proto"]
    n = sv["interval"]
    e_x = sv["E"][0]
    sigma0, rate_a, target = proto["sigma0"], proto["shear_rate"], proto["shear_strain"]
    max_rate = proto["servo_max_rate"]
    # Per-interval gain: the native servo removes servo_gain of the error per step, so over n steps
    # about n * servo_gain (small-gain limit), capped below the one-interval overshoot bound.
    gain = args.servo_gain if args.servo_gain is not None else min(0.3, n * proto["servo_gain"])
    ki = 0.25 * gain * gain
    dt = ex["dt"]
    ly0 = layout["box"][3] - layout["box"][2]
    t0 = time.time()
    screen = (work / "screen.txt").open("w")
    proc = subprocess.Popen(["stdbuf", "-o0", binary, "-log", "log.liggghts"], cwd=work, stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)

    def send(text: str):
        screen.write(">>> " + text)
        proc.stdin.write(text)
        proc.stdin.flush()

    def wait_servo(step: int):
        while True:
            line = proc.stdout.readline()
            if not line:
                raise RuntimeError("liggghts exited early; see %s" % (work / "screen.txt"))
            screen.write(line)
            if "ERROR" in line:
                raise RuntimeError("liggghts: %s" % line.strip())
            if line.startswith("SERVO"):
                v = line.split()
                if int(v[1]) == step:
                    return [float(x) for x in v[2:]]

    send((work / "in.header").read_text())
    step, rate_x, integral = 0, 0.0, 0.0
    log = []
    eps_a = 0.0
    max_steps = layout["steps"]
    while eps_a < target and step < max_steps:
        send("fix def all deform 1 x trate %.17g y trate %.17g remap x\nrun %d post no\n" % (-rate_x, -rate_a, n))
        step += n
        pxx, pyy, pxy, lx, ly = wait_servo(step)
        eps_a = -math.log(ly / ly0)
        # StressServo::rate with the strain increment per interval instead of per step.
        e = sigma0 - pxx
        trial = integral + e
        unclamped = (gain * e + ki * trial) / (e_x * n * dt) if e_x > 0 else math.copysign(max_rate, e)
        rate_x = max(-max_rate, min(max_rate, unclamped))
        if rate_x == unclamped or e * integral < 0:
            integral = trial
        log.append((step, pxx, pyy, rate_x))
    proc.stdin.close()
    proc.wait(timeout=120)
    screen.close()
    errs = [abs(p / sigma0 - 1) for (_, p, _, _) in log]
    return time.time() - t0, {"servo_interval_steps": n, "servo_sample_steps": args.servo_sample,
                              "servo_gain_per_interval": gain, "servo_stiffness_Pa": e_x,
                              "servo_max_error": max(errs) if errs else None,
                              "servo_mean_error": sum(errs) / len(errs) if errs else None}


# --------------------------------------------------------------------------------------------

def run_liggghts(work: Path, binary: str) -> float:
    t0 = time.time()
    with (work / "screen.txt").open("w") as screen:
        r = subprocess.run(["stdbuf", "-o0", binary, "-in", "in.liggghts", "-log", "log.liggghts"], cwd=work,
                           stdout=screen, stderr=subprocess.STDOUT)
    wall = time.time() - t0
    text = (work / "screen.txt").read_text(errors="replace")
    if r.returncode != 0 or "ERROR" in text:
        err = [l for l in text.splitlines() if "ERROR" in l]
        raise RuntimeError("liggghts failed (rc %d): %s; see %s" % (r.returncode, err[:3], work / "screen.txt"))
    return wall


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene", type=Path)
    ap.add_argument("--out", type=Path, required=True, help="output directory (series.csv, summary.json, grains.csv)")
    ap.add_argument("--setup", choices=["a", "b"], default="a", help="a: 2-D fix rigid (default); b: multisphere")
    ap.add_argument("--from", dest="from_state", help="start from a native state file (as clump2d run --from)")
    ap.add_argument("--steps", type=int, help="override the scene's step count")
    ap.add_argument("--clump2d", help="clump2d binary (default: build*/bin/clump2d or $CLUMP2D_BIN)")
    ap.add_argument("--liggghts", default="liggghts", help="liggghts binary")
    ap.add_argument("--servo-interval", type=int, default=40,
                    help="steps between re-issues of fix deform by the lateral stress servo (biaxial shear)")
    ap.add_argument("--servo-sample", type=int, default=10,
                    help="steps between the stress samples the servo averages over its interval")
    ap.add_argument("--servo-gain", type=float,
                    help="fraction of the lateral stress error removed per servo interval (stiffness-scaled); "
                         "default min(0.3, interval * the protocol's servo_gain)")
    ap.add_argument("--stress-average", type=int, default=1,
                    help="steps over which series rows average the stress (1 = at the output step, as natively)")
    ap.add_argument("--stress", choices=["love", "virial"], default="love",
                    help="love: clump-centroid Love stress from the pair virial (the native stress); virial: "
                         "compute pressure virial, which carries an inertial error here (see stress_lines)")
    ap.add_argument("--approximate", action="store_true",
                    help="map engines without a term-by-term counterpart approximately (noted in summary.json)")
    ap.add_argument("--stage", choices=["shear"],
                    help="map the scene's biaxial shear stage whatever its start_stage (needs --from: the state at "
                         "the end of consolidation)")
    ap.add_argument("--split", action="store_true",
                    help="a four-stage scene: run its four stages natively, then its shear here from the "
                         "consolidated state (validation/split_route.py)")
    args = ap.parse_args(argv)
    if args.stage and not args.from_state:
        ap.error("--stage shear needs --from (the state at the end of consolidation)")
    if args.split:
        return split_route.run("liggghts", route_command(args), args.scene.resolve(), args.out.resolve(),
                               find_clump2d(args.clump2d))
    try:
        work = args.out / "liggghts"
        work.mkdir(parents=True, exist_ok=True)
        ex = export_scene(find_clump2d(args.clump2d), args.scene, args.from_state, work / "export.json")
        m = map_engines(ex, args.approximate)
        map_stage(m, args.stage)
        if m["protocol"] is not None and m["protocol"]["start_stage"] != "shear":
            springs = m["protocol"].get("consolidate_mu") != 0.0 and not args.approximate
            raise MappingError(split_route.refusal(
                "liggghts", route_command(args), args.scene, args.out, m["protocol"]["start_stage"],
                "Note: LIGGGHTS cannot be given the tangential springs that consolidation with friction leaves; "
                "the shear will refuse that state: set biaxial_protocol consolidate_mu = 0, or add --approximate "
                "(springs started at zero)." if springs else ""))
        map_contact_history(ex, m, args.approximate)
        if args.setup == "a":
            layout = write_2d_inputs(ex, m, work, args)
        else:
            layout = multisphere_setup.write_inputs(ex, m, work, args)
            wall, rows, extra = multisphere_setup.run_servo(work, args.liggghts, ex, layout, args)
            s = multisphere_setup.write_outputs(ex, m, layout, work, args.out, wall, rows, extra)
            print("liggghts setup b: %d steps, %d grains, wall %.2f s; outputs in %s" %
                  (s["steps"], s["grains"], wall, args.out))
            return 0
        stages, extra = None, {}
        if layout.get("servo"):
            wall, extra = run_servo(work, args.liggghts, ex, layout, args)
            b = layout["box"]
            stages = {"default": "shear", "reference": [b[1] - b[0], b[3] - b[2]]}
        else:
            wall = run_liggghts(work, args.liggghts)
        extra["liggghts_stress"] = {"love": "clump-centroid Love stress (pair virial less the intra-body arms)",
                                    "virial": "compute pressure virial (pair + fix rigid)"}[args.stress]
        s = write_outputs(ex, m, layout, work, args.out, "a: true 2-D, fix rigid molecule + infile", wall, stages,
                          extra)
        print("liggghts setup %s: %d steps, %d grains, wall %.2f s; outputs in %s" %
              (args.setup, s["steps"], s["grains"], wall, args.out))
        return 0
    except (RuntimeError, subprocess.CalledProcessError) as e:
        print("run_case: %s" % e, file=sys.stderr)
        return 1
    except MappingError as e:
        print("run_case: cannot map the scene: %s" % e, file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
