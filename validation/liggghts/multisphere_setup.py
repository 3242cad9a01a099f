"""Setup (b) of validation/liggghts/run_case.py: quasi-2-D `fix multisphere` in a box of four mesh
walls (LIGGGHTS 3.8, 3-D, serial), the only way to exercise fix multisphere.

Mapping (validation/README.md, LIGGGHTS section, "Setup (b)"):
  * units cgs (LIGGGHTS refuses insertion regions below an absolute 1e-10 of volume; in SI that is
    a 4.6 mm cube, in cgs a 4.6 um one); a slab of thickness t = 1 m: 3-D mass = 2-D mass x 1 m,
    kn (N/m) = kn (N/m^2) x 1 m, wall stress = force / (length x t);
  * one particletemplate/multisphere per grain (element spheres at the grain's current orientation,
    coordinates relative to the disc-union centroid, `mass` and `inertia_tensor` given so that the
    template's centre of mass is that centroid), fflag on on off, tflag off off on;
  * one insert/pack per grain into a 6 um cube: LIGGGHTS places the template's Monte Carlo
    bounding-sphere centre at the random point, so a first pass reads those centres from the log and
    the second shifts each region by them;
  * walls: four planar STL meshes (type 2, friction wall_mu) with fix wall/gran hooke/stiffness;
    the stdin servo re-issues `fix move/mesh linear` every interval (unfix + fix keeps the position):
    top/bottom at -/+ rate h/2, left/right from the native StressServo formula on the wall stress.
"""
from __future__ import annotations

import csv
import json
import math
import re
import subprocess
import time
from pathlib import Path

from validation import clump2d_module, formulas
from validation.liggghts.liggghts_outputs import SERIES_COLUMNS, biaxial_results, rot
from validation.liggghts.mapping import MappingError

L = 100.0      # m -> cm
M = 1000.0     # kg -> g
T_SLAB = 1.0   # m of thickness the 2-D grains are given
F = M * L      # N -> dyn
STRESS = F / (L * L)  # Pa -> dyn/cm^2


def primes(n: int, start: int = 15485863) -> list[int]:
    out, k = [], start
    while len(out) < n:
        k += 2
        if all(k % d for d in range(3, int(k ** 0.5) + 1, 2)):
            out.append(k)
    return out


def wall_stl(path: Path, point, normal, half_len: float, zhalf: float):
    """A rectangle through `point` with normal `normal` (cm), spanning +-half_len along the wall."""
    tx, ty = -normal[1], normal[0]
    px, py = point
    c = [(px - tx * half_len, py - ty * half_len), (px + tx * half_len, py + ty * half_len)]
    v = [(c[0][0], c[0][1], -zhalf), (c[1][0], c[1][1], -zhalf), (c[1][0], c[1][1], zhalf), (c[0][0], c[0][1], zhalf)]
    fmt = lambda p: "vertex %.12g %.12g %.12g" % p
    path.write_text("solid w\n" + "".join(
        "facet normal %.6g %.6g 0\nouter loop\n%s\n%s\n%s\nendloop\nendfacet\n" % (normal[0], normal[1], fmt(a), fmt(b), fmt(c_))
        for a, b, c_ in ((v[0], v[1], v[2]), (v[0], v[2], v[3]))) + "endsolid w\n")


def header_lines(ex: dict, m: dict, box: tuple, zhalf: float) -> list:
    """The input's set-up (cgs): box, neighbours, the pair style of the mapped law, dt."""
    law = m["law"]
    kn, kt = law["kn"] * T_SLAB * F / L, law["kt"] * T_SLAB * F / L
    return [
        "# LIGGGHTS 3.8 input written by validation/liggghts/run_case.py, setup (b) quasi-2-D multisphere, cgs",
        "# scene %s (sha256 %s)" % (ex["scene_file"], ex["case_sha256"]),
        "atom_style sphere", "atom_modify map array sort 0 0", "boundary f f f", "newton off",
        "communicate single vel yes", "processors 1 1 1", "units cgs",
        "region box block %.12g %.12g %.12g %.12g %.12g %.12g units box" % (box + (-zhalf, zhalf)),
        "create_box 2 box",
        "neighbor %.12g bin" % (m["skin"] * L), "neigh_modify delay 0",
        "fix kn all property/global kn peratomtypepair 2 %.17g %.17g %.17g %.17g" % (kn, kn, kn, kn),
        "fix kt all property/global kt peratomtypepair 2 %.17g %.17g %.17g %.17g" % (kt, kt, kt, kt),
        "fix gn all property/global gamman peratomtypepair 2 %s" % " ".join(["%.17g" % law["gamma_n"]] * 4),
        "fix gt all property/global gammat peratomtypepair 2 0 0 0 0",
        "fix mu all property/global coefficientFriction peratomtypepair 2 %.17g %.17g %.17g %.17g" % (
            law["mu"], law["wall_mu"], law["wall_mu"], law["wall_mu"]),
        "pair_style gran model hooke/stiffness tangential history limitForce %s tangential_damping off" %
        ("on" if law["limit_force"] else "off"),
        "pair_coeff * *",
        "timestep %.17g" % ex["dt"],
    ]


def template_lines(grains: list, pr: list) -> list:
    """One particletemplate/multisphere per grain: its spheres in the body frame, mass, inertia."""
    templates = []
    for gi, g in enumerate(grains):
        sph = []
        for (wx, wy, r, ox, oy) in g["elements"]:
            dx, dy = rot(g["theta"], ox, oy)
            sph.append("%.12g %.12g 0 %.12g" % (dx * L, dy * L, r * L))
        mass = g["mass"] * T_SLAB * M
        j = g["inertia"] * T_SLAB * M * L * L
        templates.append(
            "fix pts%d all particletemplate/multisphere %d atom_type 1 density constant 1 nspheres %d ntry 100000 "
            "spheres %s type %d mass %.17g inertia_tensor %.17g 0 0 %.17g 0 %.17g use_volume fflag on on off "
            "tflag off off on" % (gi + 1, pr[3 * gi], len(sph), " ".join(sph), gi + 1, mass, 0.5 * j, 0.5 * j, j))
    return templates


def insertions(grains: list, pr: list, shift: list) -> list:
    """One insertion per grain, in a 6 um cube at its centroid less the placement shift (cm)."""
    half = 3e-4  # cm: a 6 um cube, 2.2e-10 cm^3 > LIGGGHTS' 1e-10 limit
    lines = []
    for gi, g in enumerate(grains):
        cx, cy, cz = g["x"] * L - shift[gi][0], g["y"] * L - shift[gi][1], -shift[gi][2]
        lines += ["fix pdd%d all particledistribution/discrete %d 1 pts%d 1.0" % (gi + 1, pr[3 * gi + 1], gi + 1),
                  "region r%d block %.12g %.12g %.12g %.12g %.12g %.12g units box" % (
                      gi + 1, cx - half, cx + half, cy - half, cy + half, cz - half, cz + half),
                  "fix ins%d all insert/pack seed %d distributiontemplate pdd%d vel constant %.12g %.12g 0 "
                  "omega constant 0 0 %.12g orientation template insert_every once overlapcheck no all_in no "
                  "region r%d particles_in_region 1 ntry_mc 10000" % (
                      gi + 1, pr[3 * gi + 2], gi + 1, g["vx"] * L, g["vy"] * L, g["omega"], gi + 1)]
    return lines


def placement_shift(work: Path, ex: dict, pr: list, lines: list) -> list:
    """Pass 1 of the placement (cm per grain). LIGGGHTS puts the template's Monte Carlo centre of mass
    (of the 3-D sphere union, whatever mass is given) at the random insertion point, and keeps the
    template's orientation. Pass 1 inserts every grain at its centroid and measures the translation
    of its atoms; pass 2 shifts each region by it. The seeds are the same, so pass 2 draws the same
    points: placement is exact."""
    grains = ex["grains"]
    zero = [(0.0, 0.0, 0.0)] * len(grains)
    (work / "in.place").write_text("\n".join(lines + insertions(grains, pr, zero) + [
        "fix integr all multisphere", "dump place all custom 1 dump.place id mol x y z",
        "dump_modify place sort id format \"%d %d %.17g %.17g %.17g\"", "run 1"]) + "\n")
    subprocess.run(["liggghts", "-in", "in.place", "-log", "log.place"], cwd=work, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    snap = (work / "dump.place").read_text().split("ITEM: TIMESTEP")[-1].split("\n")
    first = [k for k, l in enumerate(snap) if l.startswith("ITEM: ATOMS")][0]
    atoms = [l.split() for l in snap[first + 1:] if l.strip()]
    if len(atoms) != sum(len(g["elements"]) for g in grains):
        raise RuntimeError("placement pass inserted %d atoms, expected %d" % (
            len(atoms), sum(len(g["elements"]) for g in grains)))
    shift, k = [], 0
    for g in grains:
        n_e = len(g["elements"])
        a = atoms[k:k + n_e]
        k += n_e
        # Atoms are inserted grain by grain, elements in template order; one step of motion is
        # taken out (v dt).
        sx = sum(float(x[2]) for x in a) / n_e - (sum(e[0] for e in g["elements"]) / n_e + g["vx"] * ex["dt"]) * L
        sy = sum(float(x[3]) for x in a) / n_e - (sum(e[1] for e in g["elements"]) / n_e + g["vy"] * ex["dt"]) * L
        sz = sum(float(x[4]) for x in a) / n_e
        shift.append((sx, sy, sz))
    return shift


def write_inputs(ex: dict, m: dict, work: Path, args) -> dict:
    if ex["cell"]["periodic"]:
        raise MappingError("setup b is the wall box: give a scene with [[wall]]s or a walls boundary")
    proto = m["protocol"]
    if proto is None or proto["boundary"] != "walls" or proto["start_stage"] != "shear":
        raise MappingError("setup b maps the biaxial shear stage in a wall box (start_stage = \"shear\", "
                              "boundary = \"walls\", from a consolidated native state)")
    walls = {w["name"]: w for w in ex["walls"]}
    if not all(k in walls for k in ("left", "right", "bottom", "top")):
        raise MappingError("the wall box needs walls named left, right, bottom, top")
    law = m["law"]
    grains = ex["grains"]
    rmax = max(e[2] for g in grains for e in g["elements"])
    zhalf = 2.5 * rmax * L
    xl, xr = walls["left"]["point"][0], walls["right"]["point"][0]
    yb, yt = walls["bottom"]["point"][1], walls["top"]["point"][1]
    pad = 0.5 * max(xr - xl, yt - yb)
    box = ((xl - pad) * L, (xr + pad) * L, (yb - pad) * L, (yt + pad) * L)
    pr = primes(3 * len(grains) + 4)
    head = header_lines(ex, m, box, zhalf)
    templates = template_lines(grains, pr)
    shift = placement_shift(work, ex, pr, head + templates)
    ins = insertions(grains, pr, shift)
    # Each wall a rectangle through the mid-point of its side, reaching half-way into the padding
    # on both ends (mesh elements must stay inside the box).
    span = (0.5 * max(xr - xl, yt - yb) + 0.5 * pad) * L
    mid = {"left": (xl, 0.5 * (yb + yt)), "right": (xr, 0.5 * (yb + yt)), "bottom": (0.5 * (xl + xr), yb),
           "top": (0.5 * (xl + xr), yt)}
    wl = []
    for name in ("left", "right", "bottom", "top"):
        w = walls[name]
        wall_stl(work / ("wall_%s.stl" % name), (mid[name][0] * L, mid[name][1] * L), w["normal"], span, zhalf)
        wl.append("fix w%s all mesh/surface/stress file wall_%s.stl type 2" % (name, name))
    n = args.servo_interval
    out_every = int(ex["output_interval"])
    tail = wl + [
        "fix walls all wall/gran model hooke/stiffness tangential history mesh n_meshes 4 meshes wleft wright "
        "wbottom wtop limitForce %s tangential_damping off" % ("on" if law["limit_force"] else "off"),
        "fix integr all multisphere",
        "fix avw all ave/time 1 %d %d f_wleft[1] f_wright[1] f_wbottom[2] f_wtop[2]" % (n, n),
        "variable st equal step",
        "variable fl equal f_avw[1]", "variable fr equal f_avw[2]", "variable fb equal f_avw[3]",
        "variable ft equal f_avw[4]",
        "fix servo all print %d \"SERVO ${st} ${fl} ${fr} ${fb} ${ft}\" screen yes" % n,
        "dump grains all custom %d dump.atoms id mol x y vx vy omegaz" % out_every,
        "dump_modify grains sort id format \"%d %d %.17g %.17g %.17g %.17g %.17g\"",
        "thermo %d" % (out_every * 10), "thermo_style custom step atoms ke cpu",
        "run 1",
    ] + ["unfix ins%d" % (gi + 1) for gi in range(len(grains))]  # inserted: keep them out of every run's setup
    (work / "in.header").write_text("\n".join(head + templates + ins + tail) + "\n")
    # Wall stiffness estimate for the servo (biaxial_measure.cpp): (n_left + n_right) kn w / (4 h).
    nc = 0
    for g in grains:
        for (wx, wy, r, ox, oy) in g["elements"]:
            if wx - r < xl or wx + r > xr:
                nc += 1
    width, height = xr - xl, yt - yb
    e_x = max(nc, 1) * law["kn"] * width / (4.0 * height)
    return {"walls": {"xl": xl, "xr": xr, "yb": yb, "yt": yt}, "servo": {"interval": n, "E": e_x, "proto": proto},
            "steps": int(ex["steps"]) if args.steps is None else args.steps, "atoms": [len(g["elements"]) for g in grains]}


def run_servo(work: Path, binary: str, ex: dict, layout: dict, args):
    sv, w = layout["servo"], dict(layout["walls"])
    proto, n = sv["proto"], sv["interval"]
    sigma0, rate_a, target, max_rate = proto["sigma0"], proto["shear_rate"], proto["shear_strain"], proto["servo_max_rate"]
    gain = args.servo_gain if args.servo_gain is not None else min(0.3, n * proto["servo_gain"])
    ki = 0.25 * gain * gain
    dt = ex["dt"]
    h0 = w["yt"] - w["yb"]
    t0 = time.time()
    screen = (work / "screen.txt").open("w")
    proc = subprocess.Popen(["stdbuf", "-o0", binary, "-log", "log.liggghts"], cwd=work, stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)

    def send(text):
        screen.write(">>> " + text)
        proc.stdin.write(text)
        proc.stdin.flush()

    def wait_servo(step):
        while True:
            line = proc.stdout.readline()
            if not line:
                raise RuntimeError("liggghts exited early; see %s" % (work / "screen.txt"))
            screen.write(line)
            if "ERROR" in line:
                raise RuntimeError("liggghts: %s" % line.strip())
            if line.startswith("SERVO") and int(line.split()[1]) == step:
                return [float(x) for x in line.split()[2:]]

    send((work / "in.header").read_text())
    step, rate_x, integral, eps_a = 1, 0.0, 0.0, 0.0
    rows, first = [], True
    while eps_a < target and step < layout["steps"]:
        width, height = w["xr"] - w["xl"], w["yt"] - w["yb"]
        v = {"left": 0.5 * rate_x * width, "right": -0.5 * rate_x * width,
             "bottom": 0.5 * rate_a * height, "top": -0.5 * rate_a * height}
        cmds = "".join(("" if first else "unfix mv%s\n" % k) +
                       "fix mv%s all move/mesh mesh w%s linear %.17g %.17g 0\n" % (
                           k, k, v[k] * L if k in ("left", "right") else 0.0, v[k] * L if k in ("bottom", "top") else 0.0)
                       for k in ("left", "right", "bottom", "top"))
        first = False
        nrun = n - (step % n)  # land on multiples of n
        send(cmds + "run %d post no\n" % nrun)
        step += nrun
        w["xl"] += v["left"] * nrun * dt
        w["xr"] += v["right"] * nrun * dt
        w["yb"] += v["bottom"] * nrun * dt
        w["yt"] += v["top"] * nrun * dt
        fl, fr, fb, ft = wait_servo(step)
        width, height = w["xr"] - w["xl"], w["yt"] - w["yb"]
        sxx = 0.5 * (abs(fl) + abs(fr)) / (height * L * T_SLAB * L) / STRESS
        syy = 0.5 * (abs(fb) + abs(ft)) / (width * L * T_SLAB * L) / STRESS
        eps_a = -math.log(height / h0)
        rows.append((step, sxx, syy, width, height))
        e = sigma0 - sxx
        trial = integral + e
        unclamped = (gain * e + ki * trial) / (sv["E"] * n * dt)
        rate_x = max(-max_rate, min(max_rate, unclamped))
        if rate_x == unclamped or e * integral < 0:
            integral = trial
    proc.stdin.close()
    proc.wait(timeout=120)
    screen.close()
    errs = [abs(r[1] / sigma0 - 1) for r in rows]
    (work / "wall_series.json").write_text(json.dumps(rows))
    return time.time() - t0, rows, {"servo_interval_steps": n, "servo_gain_per_interval": gain,
                                    "servo_stiffness_Pa": sv["E"], "servo_max_error": max(errs),
                                    "servo_mean_error": sum(errs) / len(errs)}


def write_outputs(ex: dict, m: dict, layout: dict, work: Path, out: Path, wall: float, rows=None, extra=None) -> dict:
    """series.csv with the wall stresses (sxx_wall, syy_wall) and sin_phi from them; Love stress nan
    (multisphere adds no virial)."""
    w0 = layout["walls"]
    ref = (w0["xr"] - w0["xl"], w0["yt"] - w0["yb"])
    out_every = int(ex["output_interval"])
    dt = ex["dt"]
    total_area = sum(g["area"] for g in ex["grains"])
    srows = []
    for (step, sxx, syy, width, height) in rows:
        if step % out_every:
            continue
        r = {c: "nan" for c in SERIES_COLUMNS}
        # The wall stresses are principal (no shear stress on a frictionless-box axis): sxy = 0.
        cols = formulas.stress_invariants(sxx, syy, 0.0)
        cols.update(formulas.strains(width, height, ref[0], ref[1]))
        r.update({k: "%.10g" % v for k, v in cols.items()})
        r.update(step=step, time="%.10g" % (step * dt), stage="shear", dt="%.6g" % dt,
                 sxx_wall="%.10g" % sxx, syy_wall="%.10g" % syy,
                 solid_fraction="%.8g" % (total_area / (width * height)), sxx="nan", syy="nan")
        srows.append(r)
    out.mkdir(parents=True, exist_ok=True)
    with (out / "series.csv").open("w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=SERIES_COLUMNS)
        wr.writeheader()
        for r in srows:
            wr.writerow(r)
    summary = {"scene": ex["name"], "scene_file": ex["scene_file"], "case_sha256": ex["case_sha256"],
               "engine": "LIGGGHTS 3.8.0 (Debian liggghts 3.8.0+repack1)",
               "liggghts_setup": "b: quasi-2-D fix multisphere (cgs, slab 1 m), mesh walls, stdin wall servo",
               "steps": rows[-1][0] if rows else 0, "dt_s": dt, "wall_time_s": wall, "grains": len(ex["grains"]),
               "elements": sum(len(g["elements"]) for g in ex["grains"]), "mapping_notes": m["notes"],
               "stress": "wall force / (wall length x 1 m); sin_phi from the wall stresses"}
    summary.update(extra or {})
    summary.update(biaxial_results(srows))
    clump2d_module.mark_lateral_stress(summary, summary.get("servo_mean_error"), summary.get("servo_max_error"))
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary
