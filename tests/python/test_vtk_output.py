#!/usr/bin/python3.11
"""The VTK output, read back with VTK's own XML reader (ctest vtk_output; docs/output-format.md):
  - every .pvd collection lists its frames in time order, each frame file exists and
    vtkXMLPolyDataReader reads it without an error or a warning;
  - every dataset has its arrays with the documented components, one value per point or cell, and
    the counts of summary.json (elements, grains);
  - contacts: each line joins its two elements' centres (a's and b's periodic image) at the distance
    r_a + r_b - overlap, normal_force = fn * normal, shear_force is fs along perp(normal), and
    Coulomb holds (|fs| <= mu fn; a sliding flag only at the limit);
  - the wall box: each grain's force is the sum of its contacts' forces in the contact network
    (walls included), so that the vectors' directions and signs are those the laws applied;
  - the periodic biaxial run: the grain displacement is 0 at the start of shear and, at its end,
    the grain's motion unwrapped across the cell (the difference to the wrapped positions is a whole
    number of cell vectors, and well below a cell size);
  - the boundary: one line per wall, and the cell's closed outline equal to the cell matrix.

    test_vtk_output.py CLUMP2D_BINARY SOURCE_DIR SCRATCH_DIR
"""
import json
import math
import pathlib
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

binary, source, scratch = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
scratch.mkdir(parents=True, exist_ok=True)
failures = []


def check(name, ok, detail=""):
    print("%-58s %s %s" % (name, "ok" if ok else "FAILED", detail))
    if not ok:
        failures.append(name)


class Errors:
    """Collects what VTK reports (errors and warnings) instead of letting it scroll past."""

    def __init__(self):
        self.messages = []

    def __call__(self, obj, event):
        self.messages.append(event)


def read_vtp(path):
    reader = vtk.vtkXMLPolyDataReader()
    errors = Errors()
    reader.AddObserver("ErrorEvent", errors)
    reader.AddObserver("WarningEvent", errors)
    reader.GetExecutive().AddObserver("ErrorEvent", errors)
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput(), errors.messages


def arrays(data, where):
    fd = data.GetPointData() if where == "point" else data.GetCellData()
    return {fd.GetArrayName(i): vtk_to_numpy(fd.GetArray(i)) for i in range(fd.GetNumberOfArrays())}


def points(data):
    p = data.GetPoints()
    return vtk_to_numpy(p.GetData()) if p is not None else np.zeros((0, 3))


def lines(data):
    """The point ids of each line cell."""
    out = []
    ids = vtk.vtkIdList()
    cells = data.GetLines()
    cells.InitTraversal()
    while cells.GetNextCell(ids):
        out.append([ids.GetId(k) for k in range(ids.GetNumberOfIds())])
    return out


EXPECTED = {
    "elements": ("point", {"radius": 1, "grain": 1}),
    "grains": ("point", {"grain": 1, "orientation": 1, "velocity": 3, "velocity_fluctuation": 3, "spin": 1,
                         "displacement": 3, "force": 3, "torque": 1, "mass": 1, "area": 1, "elements": 1, "type": 1,
                         "blocked": 1}),
    "contacts": ("cell", {"normal": 3, "normal_force": 3, "shear_force": 3, "fn": 1, "fs": 1, "overlap": 1,
                          "friction_limit": 1, "sliding": 1, "element_a": 1, "element_b": 1, "grain_a": 1, "grain_b": 1, "wall": 1}),
    "boundary": ("cell", {"wall": 1, "force": 3, "velocity": 3}),
}


def read_frame(files, label, summary):
    """The four datasets of one frame (files: dataset -> path), checked for errors, arrays and counts."""
    frame = {}
    for name, (where, wanted) in EXPECTED.items():
        data, messages = read_vtp(files[name])
        ok = not messages
        got = arrays(data, where)
        count = data.GetNumberOfPoints() if where == "point" else data.GetNumberOfCells()
        for key, comps in wanted.items():
            a = got.get(key)
            shape_ok = a is not None and len(a) == count and (a.ndim == 1 if comps == 1 else a.shape[1] == comps)
            ok = ok and shape_ok
        if name == "elements":
            ok = ok and count == summary["elements"] and data.GetNumberOfVerts() == count
        if name == "grains":
            ok = ok and count == summary["grains"]
        if name in ("contacts", "boundary"):
            ok = ok and data.GetNumberOfLines() == count
        frame[name] = (data, got)
        if not ok:
            check("%s %s: read, arrays, counts" % (label, name), False, "messages %s, arrays %s" % (messages, sorted(got)))
            return None
    return frame


def contact_checks(frame, mu, label):
    """Geometry and forces of the contact network against the elements of the same frame."""
    el_data, el = frame["elements"]
    ct_data, ct = frame["contacts"]
    centres, radius = points(el_data), el["radius"]
    pts, cells = points(ct_data), lines(ct_data)
    worst_geometry = worst_vectors = worst_coulomb = worst_mu = 0.0
    n_slide = 0
    for i, ids in enumerate(cells):
        if len(ids) != 2:
            return check(label + ": contact lines have two points", False, str(ids))
        a, b, w = ct["element_a"][i], ct["element_b"][i], ct["wall"][i]
        pa, pb = pts[ids[0]], pts[ids[1]]
        n, fn, fs = ct["normal"][i], ct["fn"][i], ct["fs"][i]
        if w < 0:
            # a's centre, then b's centre or its periodic image: |pb - pa| = r_a + r_b - overlap.
            same_a = np.linalg.norm(pa - centres[a])
            dist = np.linalg.norm(pb - pa)
            worst_geometry = max(worst_geometry, same_a, abs(dist - (radius[a] + radius[b] - ct["overlap"][i])))
            worst_geometry = max(worst_geometry, np.linalg.norm(n - (pb - pa) / dist))
        else:
            # foot on the wall, then the element's centre: the gap is r - overlap.
            worst_geometry = max(worst_geometry, np.linalg.norm(pb - centres[a]),
                                 abs(np.linalg.norm(pb - pa) - (radius[a] - ct["overlap"][i])))
        t = np.array([-n[1], n[0], 0.0])
        scale = max(abs(fn), abs(fs), 1e-300)
        worst_vectors = max(worst_vectors, np.linalg.norm(ct["normal_force"][i] - fn * n) / scale,
                            np.linalg.norm(ct["shear_force"][i] - fs * t) / scale)
        # Coulomb: |fs| never above the limit the law had this step; sliding exactly at it.
        lim = ct["friction_limit"][i]
        worst_coulomb = max(worst_coulomb, abs(fs) - lim * (1 + 1e-9))
        if ct["sliding"][i] != (abs(fs) >= lim * (1 - 1e-9)):
            worst_coulomb = max(worst_coulomb, 1.0)
        n_slide += int(ct["sliding"][i])
        if mu is not None:
            # the friction in force: mu during shear (this run's laws), 0 in frictionless stages
            worst_mu = max(worst_mu, abs(lim - mu * max(fn, 0.0)) / max(abs(fn), 1e-300))
    check(label + ": contact lines join the elements (m)", worst_geometry < 1e-12, "worst %.3g" % worst_geometry)
    check(label + ": force vectors = fn n + fs perp(n)", worst_vectors < 1e-12, "worst %.3g" % worst_vectors)
    check(label + ": Coulomb |fs| <= limit; sliding iff at it", worst_coulomb <= 0.0,
          "worst excess %.3g N/m, %d sliding of %d" % (worst_coulomb, n_slide, len(cells)))
    if mu is not None:
        check(label + ": friction limit = mu fn (mu %g)" % mu, worst_mu < 1e-12, "worst %.3g" % worst_mu)
    return n_slide, len(cells)


def collections(run, summary, label):
    """Every .pvd: frames in time order, each read and checked. Returns the frames."""
    out = {}
    for name in EXPECTED:
        pvd = run / ("vtk_%s.pvd" % name)
        if not pvd.exists():
            check("%s: %s exists" % (label, pvd.name), False)
            continue
        sets = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
        times = [float(d.get("timestep")) for d in sets]
        files = [run / d.get("file") for d in sets]
        check("%s: %s lists %d frames in time order" % (label, pvd.name, len(sets)),
              len(sets) >= 3 and all(b > a for a, b in zip(times, times[1:])) and all(f.exists() for f in files))
        # vtk/<dataset>_<step>.vtp: the frame's step
        out[name] = [(t, f.name[len(name) + 1:]) for t, f in zip(times, files)]
    steps = out.get("grains", [])
    same = all(out.get(n) == steps for n in EXPECTED)
    check(label + ": the four collections list the same frames", same and bool(steps))
    frames = []
    for _, step in steps:
        f = read_frame({n: run / "vtk" / ("%s_%s" % (n, step)) for n in EXPECTED}, "%s frame %s" % (label, step), summary)
        if f is None:
            return []
        frames.append(f)
    check("%s: %d frames read by vtkXMLPolyDataReader, no error or warning" % (label, len(frames)), bool(frames))
    # Each .vtp carries its own time (FieldData TimeValue, s), the .pvd's timestep bit for bit, and
    # the reader reports it as the dataset's time: a plain file series (no .pvd) keeps the times.
    worst = []
    for (t, step), f in zip(steps, frames):
        for n in EXPECTED:
            fd = f[n][0].GetFieldData().GetArray("TimeValue")
            if fd is None or fd.GetNumberOfTuples() != 1 or fd.GetValue(0) != t:
                worst.append("%s_%s: %s" % (n, step, None if fd is None else fd.GetValue(0)))
        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(run / "vtk" / ("grains_%s" % step)))
        reader.UpdateInformation()
        told = reader.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS())
        if told != (t,):
            worst.append("grains_%s: reader time %s" % (step, told))
    check("%s: every frame's FieldData TimeValue is its .pvd time" % label, bool(frames) and not worst, "; ".join(worst[:3]))
    return frames


def snapshot(run, tag):
    """The stage-end snapshot: snapshot_<tag>_<dataset>.vtp."""
    return {n: run / ("snapshot_%s_%s.vtp" % (tag, n)) for n in EXPECTED}


def run_scene(scene_text, name):
    scene = scratch / (name + ".toml")
    scene.write_text(scene_text)
    out = scratch / name
    p = subprocess.run([binary, "run", str(scene), "--out", str(out), "--quiet"], capture_output=True, text=True)
    check(name + ": run exits 0", p.returncode == 0, p.stderr[-300:])
    return out, json.loads((out / "summary.json").read_text()) if p.returncode == 0 else None


# 1. The wall box under gravity (no damping: each grain's force is its contacts' plus m g), 1 s so
# that the grains come to rest on the walls.
box_text = (source / "cases/tests/clumps_box.toml").read_text()
box_text = box_text.replace("snapshots = true", "snapshots = true\nvtk_interval = 2500")
box_text = box_text.replace("steps = 30000", "steps = 100000")
box_text = box_text.replace('[[engine]]\ntype = "leapfrog"',
                            '[[engine]]\ntype = "gravity"\nacceleration = [0.0, -9.81]\n[[engine]]\ntype = "leapfrog"')
G = np.array([0.0, -9.81, 0.0])
box, box_summary = run_scene(box_text, "box")
if box_summary:
    frames = collections(box, box_summary, "box")
    worst_balance, wall_contacts = 0.0, 0
    for k, f in enumerate(frames):
        contact_checks(f, 0.3, "box")
        if k == 0:
            continue  # the first frame is before any step: no forces yet
        ct_data, ct = f["contacts"]
        gr_data, gr = f["grains"]
        total = np.outer(gr["mass"], G)
        for i in range(ct_data.GetNumberOfCells()):
            force_on_b = ct["normal_force"][i] + ct["shear_force"][i]
            if ct["wall"][i] >= 0:
                total[ct["grain_a"][i]] += force_on_b  # the force on the element, from the wall
                wall_contacts += 1
            else:
                total[ct["grain_b"][i]] += force_on_b
                total[ct["grain_a"][i]] -= force_on_b
        scale = max(np.abs(gr["force"]).max(), 1e-300)
        worst_balance = max(worst_balance, np.abs(total - gr["force"]).max() / scale)
    # The forces are the last step's, on the positions before its update; the frame's normals are
    # from the positions after it: they differ by the rotation of a contact in one step (3e-4 of
    # the largest force here, at impacts). A wrong sign or direction would be off by the force itself.
    check("box: grain force = its contacts' forces + m g", worst_balance < 1e-3, "worst %.3g relative" % worst_balance)
    check("box: element-wall contacts in the network", wall_contacts > 0, "%d" % wall_contacts)
    bd_data, bd = frames[-1]["boundary"]
    check("box: one boundary line per wall, no cell", list(bd["wall"]) == [0, 1, 2, 3], str(list(bd["wall"])))
    snap = read_frame(snapshot(box, "0_run"), "box snapshot", box_summary)
    check("box: the run's snapshot is the last frame's data",
          snap is not None and np.array_equal(points(snap["grains"][0]), points(frames[-1]["grains"][0])))

# 2. The periodic biaxial test (36 trimers to 3 % shear): cell outline, sliding, displacements.
bx_text = (source / "cases/tests/stability/sigma0_4MPa.toml").read_text()
bx_text = bx_text.replace("snapshots = false", "snapshots = true\nvtk_interval = 4000")
bx_text = bx_text.replace("shear_strain = 0.1", "shear_strain = 0.03")
bx, bx_summary = run_scene(bx_text, "biaxial")
if bx_summary:
    frames = collections(bx, bx_summary, "biaxial")
    slides = 0
    for f in frames:
        s, _ = contact_checks(f, None, "biaxial")
        slides += s
    check("biaxial: some contacts slide (mu = 0.5 during shear)", slides > 0, "%d contact-frames" % slides)
    start = read_frame(snapshot(bx, "2_consolidate"), "biaxial snapshot 2", bx_summary)
    end = read_frame(snapshot(bx, "3_shear"), "biaxial snapshot 3", bx_summary)
    if start and end:
        contact_checks(end, 0.5, "biaxial end of shear")
        contact_checks(read_frame(snapshot(bx, "1_equilibrate"), "biaxial snapshot 1", bx_summary), 0.0,
                       "biaxial end of the frictionless equilibration")
        cell = end["boundary"][0]
        outline = points(cell)
        h = np.array([[outline[1][0], outline[3][0]], [outline[1][1], outline[3][1]]])
        check("biaxial: the cell outline closes (5 points, 0 -> h1 -> h1+h2 -> h2 -> 0)",
              list(end["boundary"][1]["wall"]) == [-1] and lines(cell) == [[0, 1, 2, 3, 0]]
              and np.allclose(outline[2], outline[1] + outline[3], rtol=0, atol=1e-15))

        def whole_cells(now, ref, label):
            """displacement - (wrapped position now - position at the reference) = H_now K, K whole."""
            d = now["grains"][1]["displacement"][:, :2]
            moved = points(now["grains"][0])[:, :2] - points(ref["grains"][0])[:, :2]
            cell_now = points(now["boundary"][0])
            h_now = np.array([[cell_now[1][0], cell_now[3][0]], [cell_now[1][1], cell_now[3][1]]])
            k = np.linalg.solve(h_now, (d - moved).T).T
            wraps = int(np.count_nonzero(np.round(k)))
            check("biaxial: %s: displacement - wrapped motion = whole cell vectors" % label,
                  np.abs(k - np.round(k)).max() < 1e-9,
                  "worst %.3g; %d wrapped components" % (np.abs(k - np.round(k)).max(), wraps))
            return d, wraps

        # Before shear the reference is the run's start (the first frame); shear counts from the
        # end of consolidation (the state the protocol sets its strain reference on).
        whole_cells(start, frames[0], "end of consolidation, since the start")
        d, wraps = whole_cells(end, start, "end of shear, since the start of shear")
        size = min(np.linalg.norm(h[:, 0]), np.linalg.norm(h[:, 1]))
        check("biaxial: displacements far below a cell (no wrong unwrap)", np.abs(d).max() < 0.2 * size,
              "max %.3g m, cell %.3g m" % (np.abs(d).max(), size))
        check("biaxial: some grain crossed the periodic boundary in shear", wraps > 0, "%d" % wraps)

print("vtk_output: %s" % ("FAILED: " + ", ".join(failures) if failures else "ok"))
sys.exit(1 if failures else 0)
