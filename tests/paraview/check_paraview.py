"""A clump2d run opened in ParaView itself (ctest paraview_pvd, run by pvpython under xvfb-run by
tests/paraview/paraview_check.sh; docs/visualisation.md):
  - each vtk_<dataset>.pvd loads with ParaView's PVD reader, with the documented arrays and the
    collection's times (bit for bit);
  - the frames opened as a plain file series (no .pvd) report the same times: each .vtp carries
    its FieldData TimeValue;
  - the point counts are those of summary.json (elements, grains);
  - a frame renders to a PNG that is not empty (pixels other than the background);
  - the shipped macro validation/paraview/clump2d_view.py builds its pipeline (contacts as tubes
    coloured by fn, velocity arrows, discs), renders it at the last frame with the force colours
    visible, finds the run from a selected .pvd (macro mode) and runs in batch mode.

    pvpython check_paraview.py SOURCE_DIR RUN_DIR SCRATCH_DIR
"""
import glob
import json
import os
import sys
import xml.etree.ElementTree as ET

from paraview import simple as pv
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader

source, run, scratch = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(scratch, exist_ok=True)
sys.path.insert(0, os.path.join(source, "validation", "paraview"))
import clump2d_view  # noqa: E402

failures = []


def check(name, ok, detail=""):
    print("%-66s %s %s" % (name, "ok" if ok else "FAILED", detail), flush=True)
    if not ok:
        failures.append(name)


EXPECTED = {
    "elements": ("POINTS", ["radius", "grain"]),
    "grains": ("POINTS", ["grain", "orientation", "velocity", "velocity_fluctuation", "spin", "displacement", "force",
                          "torque", "mass", "area", "elements", "type", "blocked"]),
    "contacts": ("CELLS", ["normal", "normal_force", "shear_force", "fn", "fs", "overlap", "friction_limit", "sliding",
                           "element_a", "element_b", "grain_a", "grain_b", "wall"]),
    "boundary": ("CELLS", ["wall", "force", "velocity"]),
}
summary = json.load(open(os.path.join(run, "summary.json")))

pvd_times = {}
for name, (where, wanted) in EXPECTED.items():
    pvd = os.path.join(run, "vtk_%s.pvd" % name)
    sets = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
    pvd_times[name] = [float(d.get("timestep")) for d in sets]
    r = pv.PVDReader(FileName=pvd)
    r.UpdatePipelineInformation()
    got = list(r.TimestepValues)
    check("%s: PVDReader times = the collection's (%d frames)" % (os.path.basename(pvd), len(got)),
          got == pvd_times[name] and len(got) >= 3, str(got[:3]))
    r.UpdatePipeline(got[-1])
    data = r.PointData if where == "POINTS" else r.CellData
    missing = [a for a in wanted if a not in data.keys()]
    check("%s: the documented %s arrays" % (os.path.basename(pvd), where.lower()), not missing, "missing %s" % missing)
    if name in ("elements", "grains"):
        n = r.GetDataInformation().GetNumberOfPoints()
        check("%s: %d points = summary.json %s" % (os.path.basename(pvd), n, name), n == summary[name])

# A plain file series (what ParaView opens from a list of .vtp, or a run copied without its .pvd):
# the times come from each file's FieldData TimeValue, else they would be 0, 1, 2, ...
for name in EXPECTED:
    files = sorted(glob.glob(os.path.join(run, "vtk", "%s_*.vtp" % name)))
    series = pv.XMLPolyDataReader(FileName=files)
    series.UpdatePipelineInformation()
    got = list(series.TimestepValues)
    check("vtk/%s_*.vtp as a file series: times = the .pvd's" % name, got == pvd_times[name], str(got[:3]))


def png_pixels(path):
    """(width, height, rgb array of shape (n, 3))."""
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    img = reader.GetOutput()
    w, h, _ = img.GetDimensions()
    rgb = vtk_to_numpy(img.GetPointData().GetScalars())[:, :3].astype(int)
    return w, h, rgb


def not_background(rgb):
    return int(((rgb != 255).any(axis=1)).sum())


# A plain frame: the elements of the last frame as points, on white.
view = pv.CreateView("RenderView")
view.ViewSize = [400, 300]
view.UseColorPaletteForBackground = 0
view.Background = [1.0, 1.0, 1.0]
view.OrientationAxesVisibility = 0
elements = pv.PVDReader(FileName=os.path.join(run, "vtk_elements.pvd"))
view.ViewTime = pvd_times["elements"][-1]
shown = pv.Show(elements, view)
shown.SetRepresentationType("Points")
shown.ColorArrayName = ["POINTS", ""]
shown.AmbientColor = shown.DiffuseColor = [0.1, 0.1, 0.1]
shown.PointSize = 6
view.ResetCamera()
pv.Render(view)
frame = os.path.join(scratch, "frame.png")
pv.SaveScreenshot(frame, view, ImageResolution=[400, 300])
w, h, rgb = png_pixels(frame)
n = not_background(rgb)
check("a frame renders to PNG (400 x 300, pixels other than the background)", (w, h) == (400, 300) and n > 200,
      "%d x %d, %d drawn pixels" % (w, h, n))
pv.Delete(shown)
pv.Delete(elements)
pv.Delete(view)

# The shipped macro, at the last frame.
view = pv.CreateView("RenderView")
view.ViewSize = [600, 500]
parts = clump2d_view.open_run(run, view, "last")
check("macro: at the last frame", parts["time"] == pvd_times["grains"][-1], str(parts["time"]))
tube_display = pv.GetDisplayProperties(parts["tubes"], view)
check("macro: contact network as tubes coloured by fn", list(tube_display.ColorArrayName) == ["POINTS", "fn"],
      str(list(tube_display.ColorArrayName)))
n_contacts = parts["sources"]["contacts"].GetDataInformation().GetNumberOfCells()
n_tube_cells = parts["tubes"].GetDataInformation().GetNumberOfCells()
check("macro: a tube per contact line (%d contacts)" % n_contacts, n_contacts > 0 and n_tube_cells >= n_contacts,
      "%d tube cells" % n_tube_cells)
check("macro: velocity arrows", list(parts["arrows"].OrientationArray) == ["POINTS", "velocity"] and
      parts["arrows"].GetDataInformation().GetNumberOfPoints() > 0)
fn_lo, fn_hi = parts["fn_range"]
check("macro: colour range = the frame's fn range", fn_hi > fn_lo > -1e300, "%g .. %g N/m" % (fn_lo, fn_hi))
shot = os.path.join(scratch, "macro.png")
pv.SaveScreenshot(shot, view, ImageResolution=[600, 500])
w, h, rgb = png_pixels(shot)
grey = int(((abs(rgb[:, 0] - rgb[:, 2]) < 12) & (rgb[:, 0] > 150) & (rgb[:, 0] < 220)).sum())
# Inferno's warm half (purple to yellow): red well above blue.
warm = int((rgb[:, 0] - rgb[:, 2] > 80).sum())
check("macro: renders discs (grey) and force-coloured tubes", grey > 2000 and warm > 200,
      "%d grey, %d force-coloured pixels of %d" % (grey, warm, w * h))

# Macro mode: the run is the directory of the selected .pvd.
selected = pv.PVDReader(FileName=os.path.join(run, "vtk_grains.pvd"))
pv.SetActiveSource(selected)
found = clump2d_view.active_run_dir()
check("macro mode: the run found from the selected vtk_grains.pvd", os.path.samefile(found, run), found)

batch_png = os.path.join(scratch, "batch.png")
clump2d_view.batch([run, "--png", batch_png, "--last", "--size", "320", "240"])
w, h, rgb = png_pixels(batch_png)
check("batch mode: --png --last --size 320 240", (w, h) == (320, 240) and not_background(rgb) > 500)

if failures:
    print("paraview_pvd: FAILED: " + ", ".join(failures))
    sys.exit(1)
print("paraview_pvd: ok")
