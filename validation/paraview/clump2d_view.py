"""A clump2d run in ParaView: grains as filled discs (one per circular element), the contact
network as tubes coloured by the normal force fn (tube radius grows with |fn|), arrows for the
grains' velocities, and the walls or the periodic cell as black lines.

Three ways to use it (docs/visualisation.md):
  - ParaView GUI, as a macro: Macros > Import new macro... > this file. Open a run's
    vtk_grains.pvd (or any vtk_*.pvd / snapshot_*.vtp of the run), select it, click the macro.
  - ParaView's Python shell: exec(open(".../clump2d_view.py").read()); open_run("RUN_DIR").
  - Batch, with no display: xvfb-run -a pvpython clump2d_view.py RUN_DIR --png frame.png [--last]
    (Debian's ParaView renders through X, so it needs xvfb-run where there is no display.)

A run with `[scene] vtk_interval = N` has the time series vtk_<dataset>.pvd; a run without it
shows its last stage-end snapshot (snapshot_<i>_<stage>_<dataset>.vtp). Arrays and units:
docs/output-format.md, "VTK output".
"""
import glob
import os
import sys

from paraview import simple as pv

DATASETS = ("elements", "grains", "contacts", "boundary")


def run_files(run_dir):
    """dataset -> the file to open: the .pvd time series, else the last stage-end snapshot."""
    pvds = {d: os.path.join(run_dir, "vtk_%s.pvd" % d) for d in DATASETS}
    if all(os.path.isfile(p) for p in pvds.values()):
        return pvds
    snaps = sorted(glob.glob(os.path.join(run_dir, "snapshot_*_elements.vtp")),
                   key=lambda p: int(os.path.basename(p).split("_")[1]))
    if not snaps:
        raise SystemExit("clump2d_view: %s has neither vtk_*.pvd nor snapshot_*.vtp files "
                         "(is it a clump2d run directory?)" % run_dir)
    stem = snaps[-1][:-len("elements.vtp")]
    files = {d: stem + d + ".vtp" for d in DATASETS}
    missing = [f for f in files.values() if not os.path.isfile(f)]
    if missing:
        raise SystemExit("clump2d_view: missing %s" % ", ".join(missing))
    return files


def reader(path, name):
    src = pv.PVDReader(FileName=path) if path.endswith(".pvd") else pv.XMLPolyDataReader(FileName=[path])
    pv.RenameSource(name, src)
    return src


def data_range(source, where, array, component=-1):
    info = source.GetDataInformation()
    data = info.GetPointDataInformation() if where == "POINTS" else info.GetCellDataInformation()
    arr = data.GetArrayInformation(array)
    return arr.GetComponentRange(component) if arr is not None else (0.0, 0.0)


def show_discs(src, view, parts, r_mean, r_hi):
    # Elements: a disc per element, radius = the element's (a sphere of radius 0.5 at scale 1 seen
    # from +z, hence the factor 2 on the radius array), lit flat.
    discs = pv.Glyph(registrationName="grains (discs)", Input=src["elements"], GlyphType="Sphere")
    discs.GlyphType.ThetaResolution = 32
    discs.GlyphType.PhiResolution = 8
    discs.ScaleArray = ["POINTS", "radius"]
    discs.ScaleFactor = 2.0
    discs.OrientationArray = ["POINTS", "No orientation array"]
    discs.GlyphMode = "All Points"
    # Below the plane z = 0 by the largest radius, so that the tubes and arrows (in the plane) are
    # drawn over the discs, not inside them.
    discs_below = pv.Transform(registrationName="grains (discs, below the plane)", Input=discs)
    discs_below.Transform = "Transform"
    discs_below.Transform.Translate = [0.0, 0.0, -1.01 * r_hi]
    d = pv.Show(discs_below, view)
    d.ColorArrayName = ["POINTS", ""]
    d.AmbientColor = d.DiffuseColor = [0.72, 0.72, 0.75]
    d.Ambient, d.Diffuse = 1.0, 0.0
    parts["discs"] = discs


def show_contacts(src, view, parts, r_mean, r_hi):
    # Contact network: lines (a's centre to b's, or to the wall's foot) as tubes, coloured by fn
    # (N/m, compression positive), radius from 1 to 6 x 0.06 mean element radii over the frame's
    # range of |fn|. Tube varies its radius by point scalars, hence |fn| to point data.
    absfn = pv.Calculator(registrationName="contacts |fn|", Input=src["contacts"])
    absfn.AttributeType = "Cell Data"
    absfn.Function = "abs(fn)"
    absfn.ResultArrayName = "abs_fn"
    points = pv.CellDatatoPointData(registrationName="contacts (point data)", Input=absfn)
    points.ProcessAllArrays = 1
    tubes = pv.Tube(registrationName="contact network (tubes)", Input=points)
    tubes.Scalars = ["POINTS", "abs_fn"]
    tubes.Vectors = ["POINTS", "normal"]
    tubes.VaryRadius = "By Scalar"
    tubes.Radius = 0.06 * r_mean
    tubes.RadiusFactor = 6.0
    tubes.NumberofSides = 12
    t = pv.Show(tubes, view)
    pv.ColorBy(t, ("POINTS", "fn"))
    lut = pv.GetColorTransferFunction("fn")
    lut.ApplyPreset("Inferno (matplotlib)", True)
    fn_lo, fn_hi = data_range(src["contacts"], "CELLS", "fn", 0)
    lut.RescaleTransferFunction(fn_lo, fn_hi if fn_hi > fn_lo else fn_lo + 1.0)
    t.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "contact fn (N/m)"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]
    parts["tubes"] = tubes
    parts["fn_range"] = (fn_lo, fn_hi)


def show_velocities(src, view, parts, r_mean, r_hi):
    # Velocities: an arrow per grain centroid, length ∝ |v|; the fastest grain's arrow is three
    # mean element radii long.
    arrows = pv.Glyph(registrationName="velocity (arrows)", Input=src["grains"], GlyphType="Arrow")
    arrows.OrientationArray = ["POINTS", "velocity"]
    arrows.ScaleArray = ["POINTS", "velocity"]
    v_max = data_range(src["grains"], "POINTS", "velocity", -1)[1]
    arrows.ScaleFactor = 3.0 * r_mean / v_max if v_max > 0 else r_mean
    arrows.GlyphMode = "All Points"
    a = pv.Show(arrows, view)
    a.ColorArrayName = ["POINTS", ""]
    a.AmbientColor = a.DiffuseColor = [0.10, 0.35, 0.80]
    parts["arrows"] = arrows


def show_boundary(src, view, parts, r_mean, r_hi):
    # Walls (lines across the assembly) and the periodic cell (its outline), black.
    b = pv.Show(src["boundary"], view)
    b.ColorArrayName = ["POINTS", ""]
    b.AmbientColor = b.DiffuseColor = [0.0, 0.0, 0.0]
    b.LineWidth = 2.0
    parts["boundary"] = src["boundary"]


def open_run(run_dir, view=None, time=None):
    """Builds the pipeline in `view` (default: the active render view) at `time` (s; default the
    view's time; "last" for the series' last frame). Returns its parts by name."""
    run_dir = os.path.abspath(run_dir)
    files = run_files(run_dir)
    view = view or pv.GetActiveViewOrCreate("RenderView")
    src = {d: reader(files[d], "clump2d %s" % d) for d in DATASETS}
    times = list(src["grains"].TimestepValues or [])
    if time == "last":
        time = times[-1] if times else 0.0
    if time is not None:
        scene = pv.GetAnimationScene()
        scene.UpdateAnimationUsingDataTimeSteps()
        scene.AnimationTime = time
        view.ViewTime = time
    t_now = view.ViewTime
    for s in src.values():
        s.UpdatePipeline(t_now)
    parts = {"view": view, "sources": src, "files": files, "time": t_now, "times": times}
    # The scale of the picture: the mean element radius (m) sets tube and arrow sizes.
    r_lo, r_hi = data_range(src["elements"], "POINTS", "radius", 0)
    r_mean = 0.5 * (r_lo + r_hi) if r_hi > 0 else 1e-3

    show_discs(src, view, parts, r_mean, r_hi)
    show_contacts(src, view, parts, r_mean, r_hi)
    show_velocities(src, view, parts, r_mean, r_hi)
    show_boundary(src, view, parts, r_mean, r_hi)

    view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.InteractionMode = "2D"
    view.OrientationAxesVisibility = 0
    view.ResetCamera()
    pv.SetActiveSource(parts["tubes"])
    pv.Render(view)
    return parts


def active_run_dir():
    """Macro mode: the directory of the selected source's file (a vtk_*.pvd or *.vtp of a run)."""
    src = pv.GetActiveSource()
    name = None
    if src is not None and hasattr(src, "FileName"):
        name = src.FileName
        if isinstance(name, (list, tuple)):
            name = name[0] if name else None
    if not name:
        raise SystemExit("clump2d_view: open a run's vtk_grains.pvd (or a snapshot .vtp), select it, "
                         "then run the macro")
    d = os.path.dirname(os.path.abspath(str(name)))
    return os.path.dirname(d) if os.path.basename(d) == "vtk" else d


def batch(argv):
    """pvpython clump2d_view.py RUN_DIR [--png FILE] [--last] [--size W H]"""
    if not argv or argv[0].startswith("-"):
        raise SystemExit(batch.__doc__)
    run_dir, png, last, size = argv[0], None, False, [1200, 1000]
    i = 1
    while i < len(argv):
        if argv[i] == "--png" and i + 1 < len(argv):
            png, i = argv[i + 1], i + 2
        elif argv[i] == "--last":
            last, i = True, i + 1
        elif argv[i] == "--size" and i + 2 < len(argv):
            size, i = [int(argv[i + 1]), int(argv[i + 2])], i + 3
        else:
            raise SystemExit("clump2d_view: unknown argument %s\n%s" % (argv[i], batch.__doc__))
    view = pv.CreateView("RenderView")
    view.ViewSize = size
    parts = open_run(run_dir, view, "last" if last else None)
    if png:
        pv.SaveScreenshot(png, view, ImageResolution=size)
        print(png)
    return parts


if __name__ == "__main__":
    if len(sys.argv) > 1:
        batch(sys.argv[1:])
    else:
        open_run(active_run_dir())
