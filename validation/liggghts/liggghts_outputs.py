"""Outputs of validation/liggghts/run_case.py setup (a): the LIGGGHTS dumps read back into the native
series.csv columns, summary.json keys and per-grain trajectories (grains.csv)."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from validation import clump2d_module, formulas

# Columns of the native series.csv (run/result_schema.cpp, from the module); what LIGGGHTS cannot
# provide is written as "nan".
SERIES_COLUMNS = clump2d_module.import_clump2d().series_columns()


def rot(theta: float, x: float, y: float) -> tuple[float, float]:
    c, s = math.cos(theta), math.sin(theta)
    return c * x - s * y, s * x + c * y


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
            row.update({k: "%.10g" % v for k, v in formulas.shear_row(pxx, pyy, pxy, lx, ly, ref, area).items()})
            row["solid_fraction"] = "%.8g" % (total_area / area)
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
    clump2d_module.mark_lateral_stress(summary, summary.get("servo_mean_error"), summary.get("servo_max_error"))
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def biaxial_results(rows: list[dict]) -> dict:
    """Same keys as the native summary.json, by the native runner's function (rows of sin_phi nan left out)."""
    return clump2d_module.shear_results(rows)
