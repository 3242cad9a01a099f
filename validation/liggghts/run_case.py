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
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent

# Columns of the native series.csv (standalone/core/runner.cpp kColumns); what LIGGGHTS cannot
# provide is written as "nan".
SERIES_COLUMNS = ("step,time,stage,eps_xx,eps_yy,eps_a,eps_v,sxx,syy,sxy,p,q,sin_phi,sxx_wall,syy_wall,"
                  "coordination,unbalanced,kinetic,solid_fraction,elastic,boundary_work,gravity_work,"
                  "friction_dissipation,viscous_dissipation,local_damping_dissipation,dashpot_dissipation,"
                  "energy_error,dt,max_overlap_ratio").split(",")

# Radius of the companion atom that makes a one-element grain a valid fix rigid body (fix rigid
# needs >= 2 atoms per body), relative to the element radius. It sits inside the element at half
# its radius from the centre, so it touches nothing unless an overlap exceeds half a radius.
PHANTOM_RADIUS = 1e-4
PHANTOM_OFFSET = 0.5


class MappingError(Exception):
    pass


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
# Engine mapping
# --------------------------------------------------------------------------------------------

def map_engines(ex: dict, approximate: bool) -> dict:
    """Reads the native engine list into the LIGGGHTS settings; refuses what has no counterpart."""
    m = {"law": None, "skin": None, "protocol": None, "notes": []}
    rmax = max(e[2] for g in ex["grains"] for e in g["elements"])
    for eng in ex["engines"]:
        t, p = eng["type"], eng["params"]
        if t == "verlet_collider":
            m["skin"] = p["skin"] if p.get("skin", 0) > 0 else p["skin_factor"] * rmax
        elif t == "liggghts_hooke_stiffness":
            if p.get("affine_velocity", 0) and ex["cell"]["periodic"]:
                raise MappingError("liggghts_hooke_stiffness affine_velocity = true has no LIGGGHTS counterpart "
                                   "(fix deform remap x leaves the affine field out of contact velocities)")
            m["law"] = {"kn": p["kn"], "kt": p["kt"], "gamma_n": p["gamma_n"], "mu": p["mu"],
                        "wall_mu": p.get("wall_mu", p["mu"]), "limit_force": bool(p["limit_force"])}
        elif t == "linear_spring":
            if not approximate:
                raise MappingError("linear_spring is not hooke/stiffness term by term (scalar shear force carried by "
                                   "the frame, not a projected displacement): use liggghts_hooke_stiffness, or pass "
                                   "--approximate")
            m["law"] = {"kn": p["kn"], "kt": p["ks"], "gamma_n": 0.0, "mu": p["mu"],
                        "wall_mu": p.get("wall_mu", p["mu"]), "limit_force": True}
            m["notes"].append("linear_spring mapped approximately onto hooke/stiffness tangential history")
        elif t == "leapfrog":
            pass  # fix rigid: velocity Verlet, the same positions as leapfrog (see README)
        elif t == "critical_timestep":
            m["notes"].append("critical_timestep: LIGGGHTS uses the exported dt %.6g s" % ex["dt"])
        elif t == "biaxial_protocol":
            m["protocol"] = p
        elif t in ("local_damping", "global_damping", "contact_dashpot", "gravity") and approximate:
            m["notes"].append("%s has no term-by-term LIGGGHTS counterpart: left out" % t)
        else:
            raise MappingError("engine %s has no LIGGGHTS counterpart in this generator (validation/README.md "
                               "lists the mappings)" % t)
    if m["law"] is None:
        raise MappingError("the scene lists no contact law LIGGGHTS can run (liggghts_hooke_stiffness)")
    if m["skin"] is None:
        m["skin"] = 0.3 * rmax
    return m


# --------------------------------------------------------------------------------------------
# Setup (a): true 2-D with fix rigid
# --------------------------------------------------------------------------------------------

def rot(theta: float, x: float, y: float) -> tuple[float, float]:
    c, s = math.cos(theta), math.sin(theta)
    return c * x - s * y, s * x + c * y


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
    zhalf = 2 * rmax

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

    law = m["law"]
    out_every = int(ex["output_interval"])
    steps = int(ex["steps"]) if args.steps is None else args.steps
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
        "fix kn all property/global kn peratomtypepair 1 %.17g" % law["kn"],
        "fix kt all property/global kt peratomtypepair 1 %.17g" % law["kt"],
        "fix gn all property/global gamman peratomtypepair 1 %.17g" % law["gamma_n"],
        "fix gt all property/global gammat peratomtypepair 1 0",
        "fix mu all property/global coefficientFriction peratomtypepair 1 %.17g" % law["mu"],
        "pair_style gran model hooke/stiffness tangential history limitForce %s tangential_damping off" %
        ("on" if law["limit_force"] else "off"),
        "pair_coeff * *",
        "timestep %.17g" % ex["dt"],
        "fix integ all rigid molecule infile rigid.infile force * on on off torque * off off on %s" %
        " ".join(blocked_lines),
        "compute pr all pressure thermo_temp virial",
        # The virial fix rigid adds (constraint forces from set_xv with the previous step's forces and
        # set_v with this step's) cancels the intra-body pair virial only up to f(n) - f(n-1): the
        # instantaneous value is noisy in a dynamic packing. Its average over k consecutive steps
        # telescopes that mismatch away (README); series rows and the servo read such averages.
        "fix avg all ave/time 1 %d %d c_pr[1] c_pr[2] c_pr[4]" % (args.stress_average, out_every),
        "variable st equal step", "variable pxx equal f_avg[1]", "variable pyy equal f_avg[2]",
        "variable pxy equal f_avg[3]", "variable lx equal lx", "variable ly equal ly",
        "fix series all print %d \"${st} ${pxx} ${pyy} ${pxy} ${lx} ${ly}\" file series_raw.txt screen no" %
        out_every,
        "dump grains all custom %d dump.atoms id mol xu yu vx vy omegaz" % out_every,
        "dump_modify grains sort id format \"%s\"" % dump_fmt,
        "thermo %d" % max(out_every, steps // 20 or 1),
        "thermo_style custom step atoms ke cpu",
    ]
    proto = m["protocol"]
    layout = {"atom_of_grain": atom_of_grain, "periodic": periodic, "steps": steps, "box": box}
    if proto is not None:
        if not periodic or proto["boundary"] != "periodic":
            raise MappingError("setup a maps the periodic biaxial protocol; a wall box is setup b")
        if proto["start_stage"] != "shear":
            raise MappingError("only the shear stage is mapped (start_stage = \"shear\", from a native state after "
                               "consolidation with zero tangential springs, e.g. consolidate_mu = 0)")
        n = args.servo_interval
        lines += ["fix avs all ave/time 1 %d %d c_pr[1] c_pr[2] c_pr[4]" % (n, n),
                  "variable sxx equal f_avs[1]", "variable syy equal f_avs[2]", "variable sxy equal f_avs[3]",
                  "fix servo all print %d \"SERVO ${st} ${sxx} ${syy} ${sxy} ${lx} ${ly}\" screen yes" % n]
        (work / "in.header").write_text("\n".join(lines) + "\n")
        layout["servo"] = {"interval": n, "E": affine_stiffness(ex, law), "proto": proto}
    else:
        lines += ["run %d" % steps]
        (work / "in.liggghts").write_text("\n".join(lines) + "\n")
    return layout


def affine_stiffness(ex: dict, law: dict) -> tuple[float, float]:
    """dsigma/deps of the Love stress at fixed grain positions (biaxial_measure.cpp servo_stiffness), Pa,
    from the touching pairs of the starting state."""
    els = [(gi, e) for gi, g in enumerate(ex["grains"]) for e in g["elements"]]
    h = ex["cell"]["h"]
    area = h[0][0] * h[1][1] - h[0][1] * h[1][0]
    exx = eyy = 0.0
    for a, b, ix, iy, _, _ in ex["touching_pairs"]:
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
    return time.time() - t0, {"servo_interval_steps": n, "servo_gain_per_interval": gain, "servo_stiffness_Pa": e_x,
                              "servo_max_error": max(errs) if errs else None,
                              "servo_mean_error": sum(errs) / len(errs) if errs else None}


# --------------------------------------------------------------------------------------------
# Output parsing
# --------------------------------------------------------------------------------------------

def read_dump(path: Path):
    """Yields (step, {atom id: (mol, x, y, vx, vy, wz)}) for each snapshot, each step once."""
    seen = set()
    with path.open() as f:
        while True:
            line = f.readline()
            if not line:
                return
            if not line.startswith("ITEM: TIMESTEP"):
                continue
            step = int(f.readline())
            f.readline()
            n = int(f.readline())
            for _ in range(4):
                f.readline()
            f.readline()  # ITEM: ATOMS ...
            atoms = {}
            for _ in range(n):
                v = f.readline().split()
                atoms[int(v[0])] = (int(v[1]), float(v[2]), float(v[3]), float(v[4]), float(v[5]), float(v[6]))
            if step in seen:
                continue
            seen.add(step)
            yield step, atoms


def grain_states(ex: dict, layout: dict, atoms: dict, prev_theta: list[float] | None):
    """Reconstructs centroid, angle, velocity and spin of each grain from its atoms."""
    out = []
    for gi, (g, lay) in enumerate(zip(ex["grains"], layout["atom_of_grain"])):
        ids = list(range(lay["first"], lay["first"] + lay["count"]))
        offs = lay["offsets"]
        # The angle from the atom pair farthest apart in the body frame.
        best, bi, bj = -1.0, 0, 1
        for i in range(len(ids)):
            for j in range(i + 1, len(ids)):
                d = (offs[j][0] - offs[i][0]) ** 2 + (offs[j][1] - offs[i][1]) ** 2
                if d > best:
                    best, bi, bj = d, i, j
        ai, aj = atoms[ids[bi]], atoms[ids[bj]]
        ang_world = math.atan2(aj[2] - ai[2], aj[1] - ai[1])
        ang_body = math.atan2(offs[bj][1] - offs[bi][1], offs[bj][0] - offs[bi][0])
        theta = ang_world - ang_body
        ref = prev_theta[gi] if prev_theta is not None else g["theta"]
        theta += 2 * math.pi * round((ref - theta) / (2 * math.pi))
        # Centroid from the mean of the atoms (less round-off than one atom).
        sx = sy = svx = svy = 0.0
        for k, aidx in enumerate(ids):
            a = atoms[aidx]
            dx, dy = rot(theta, offs[k][0], offs[k][1])
            sx += a[1] - dx
            sy += a[2] - dy
            w = a[5]
            svx += a[3] + w * dy
            svy += a[4] - w * dx
        n = len(ids)
        out.append((sx / n, sy / n, theta, svx / n, svy / n, atoms[ids[0]][5]))
    return out


def principal(sxx: float, syy: float, sxy: float) -> tuple[float, float]:
    c = 0.5 * (sxx + syy)
    r = math.sqrt(0.25 * (sxx - syy) ** 2 + sxy ** 2)
    return c + r, c - r


def write_outputs(ex: dict, m: dict, layout: dict, work: Path, out: Path, setup: str, wall_time: float,
                  stages: dict | None = None, extra: dict | None = None) -> dict:
    grains = ex["grains"]
    total_area = sum(g["area"] for g in grains)
    raw = {}
    rawp = work / "series_raw.txt"
    if rawp.exists():
        for line in rawp.read_text().splitlines():
            if line.startswith("#") or not line.strip():
                continue
            v = line.split()
            raw[int(v[0])] = [float(x) for x in v[1:]]
    dt = ex["dt"]
    ref = ex.get("strain_reference") or [0, 0]
    if stages and "reference" in stages:
        ref = stages["reference"]
    rows, grain_rows = [], []
    prev = None
    for step, atoms in read_dump(work / "dump.atoms"):
        st = grain_states(ex, layout, atoms, prev)
        prev = [s[2] for s in st]
        ke = sum(0.5 * g["mass"] * (s[3] ** 2 + s[4] ** 2) + 0.5 * g["inertia"] * s[5] ** 2
                 for g, s in zip(grains, st))
        for gi, s in enumerate(st):
            grain_rows.append((step, gi) + s)
        row = {c: "nan" for c in SERIES_COLUMNS}
        row.update(step=step, time="%.10g" % (step * dt), stage=(stages or {}).get("default", "run"),
                   kinetic="%.10g" % ke, dt="%.6g" % dt)
        if layout["periodic"] and step in raw:
            pxx, pyy, pxy, lx, ly = raw[step]
            area = lx * ly
            row["sxx"], row["syy"], row["sxy"] = "%.10g" % pxx, "%.10g" % pyy, "%.10g" % pxy
            s1, s3 = principal(pxx, pyy, pxy)
            p, q = 0.5 * (s1 + s3), 0.5 * (s1 - s3)
            row["p"], row["q"] = "%.10g" % p, "%.10g" % q
            row["sin_phi"] = "%.10g" % (q / p if p > 0 else 0.0)
            row["solid_fraction"] = "%.8g" % (total_area / area)
            if ref[0] > 0 and ref[1] > 0:
                row["eps_xx"] = "%.10g" % (-math.log(lx / ref[0]))
                row["eps_yy"] = "%.10g" % (-math.log(ly / ref[1]))
                row["eps_a"] = row["eps_yy"]
                row["eps_v"] = "%.10g" % ((area - ref[0] * ref[1]) / (ref[0] * ref[1]))
        rows.append(row)
    out.mkdir(parents=True, exist_ok=True)
    with (out / "series.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=SERIES_COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow(r)
    with (out / "grains.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["step", "grain", "x", "y", "theta", "vx", "vy", "omega"])
        for r in grain_rows:
            w.writerow([r[0], r[1]] + ["%.17g" % v for v in r[2:]])
    summary = {
        "scene": ex["name"], "scene_file": ex["scene_file"], "case_sha256": ex["case_sha256"], "seed": ex["seed"],
        "engine": "LIGGGHTS 3.8.0 (Debian liggghts 3.8.0+repack1)", "liggghts_setup": setup,
        "steps": rows[-1]["step"] if rows else 0, "time_s": (rows[-1]["step"] if rows else 0) * dt, "dt_s": dt,
        "wall_time_s": wall_time, "grains": len(grains), "elements": sum(len(g["elements"]) for g in grains),
        "stop_reason": "step limit", "mapping_notes": m["notes"],
        "velocity_convention": "full-step v(n) (velocity Verlet); the native series holds leapfrog v(n+1/2)",
    }
    summary.update(extra or {})
    summary.update(biaxial_results(rows))
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def biaxial_results(rows: list[dict]) -> dict:
    """Same keys as runner.cpp biaxial_results, from the shear-stage rows."""
    shear = [r for r in rows if r["stage"] == "shear" and r["sin_phi"] != "nan"]
    if not shear:
        return {}
    f = lambda r, k: float(r[k])
    peak = max(shear, key=lambda r: f(r, "sin_phi"))
    res = {"sin_phi_max": f(peak, "sin_phi"),
           "phi_max_deg": math.degrees(math.asin(max(-1, min(1, f(peak, "sin_phi"))))),
           "eps_a_at_peak": f(peak, "eps_a"), "dilation_at_18": None}
    for a, b in zip(shear, shear[1:]):
        if f(a, "eps_a") <= 0.18 <= f(b, "eps_a") and f(b, "eps_a") > f(a, "eps_a"):
            w = (0.18 - f(a, "eps_a")) / (f(b, "eps_a") - f(a, "eps_a"))
            res["dilation_at_18"] = f(a, "eps_v") + w * (f(b, "eps_v") - f(a, "eps_v"))
            break
    last = f(shear[-1], "eps_a")
    tail = [f(r, "sin_phi") for r in shear if f(r, "eps_a") >= last - 0.02]
    res["phi_residual_deg"] = math.degrees(math.asin(max(-1, min(1, sum(tail) / len(tail)))))
    res["eps_a_final"] = last
    res["eps_v_final"] = f(shear[-1], "eps_v")
    return res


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
    ap.add_argument("--servo-gain", type=float,
                    help="fraction of the lateral stress error removed per servo interval (stiffness-scaled); "
                         "default min(0.3, interval * the protocol's servo_gain)")
    ap.add_argument("--stress-average", type=int, default=10,
                    help="steps over which series rows average LIGGGHTS' virial stress (1 = instantaneous)")
    ap.add_argument("--approximate", action="store_true",
                    help="map engines without a term-by-term counterpart approximately (noted in summary.json)")
    args = ap.parse_args(argv)
    try:
        work = args.out / "liggghts"
        work.mkdir(parents=True, exist_ok=True)
        ex = export_scene(find_clump2d(args.clump2d), args.scene, args.from_state, work / "export.json")
        m = map_engines(ex, args.approximate)
        if args.setup == "a":
            layout = write_2d_inputs(ex, m, work, args)
        else:
            try:
                import multisphere_setup  # noqa: E402  (setup b lives in its own file)
            except ImportError:
                raise MappingError("setup b (quasi-2-D multisphere in a wall box) is not implemented yet: see "
                                   "validation/README.md, LIGGGHTS section, 'Setup (b)'")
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
        s = write_outputs(ex, m, layout, work, args.out, "a: true 2-D, fix rigid molecule + infile", wall, stages,
                          extra)
        print("liggghts setup %s: %d steps, %d grains, wall %.2f s; outputs in %s" %
              (args.setup, s["steps"], s["grains"], wall, args.out))
        return 0
    except (RuntimeError, subprocess.CalledProcessError) as e:
        print("run_case: %s" % e, file=sys.stderr)
        return 1
    except Exception as e:  # noqa: BLE001  (multisphere_setup raises run_case.MappingError from its own import)
        if type(e).__name__ != "MappingError":
            raise
        print("run_case: cannot map the scene: %s" % e, file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.path.insert(0, str(HERE))
    sys.exit(main())
