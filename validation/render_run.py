#!/usr/bin/python3.11
"""Pictures of a clump2d run without a display (`clump2d render`): PNG frames of its VTK output,
and an MP4 of them when ffmpeg is installed.

Usage: render_run.py RUN_DIR (--frame N | --all | --list) [--out DIR] [--color-by FIELD]
                     [--width PX] [--force-width PT] [--fps N] [--no-mp4]

Frames: the run's VTK time series (vtk_<dataset>.pvd, `[scene] vtk_interval`), else its stage-end
snapshots (snapshot_<i>_<stage>_<dataset>.vtp), numbered from 0 in time order (`--list` prints
them). Each PNG shows
  - every circular element of every grain, filled, coloured by the grain's FIELD (--color-by:
    speed, spin, orientation, displacement, force, torque, mass, area, type, grain, or none; a
    vector field by its magnitude), one colour scale for all the frames rendered;
  - every contact as a line from a's centre to b's (or to the wall), width proportional to the
    contact force |f| = sqrt(fn^2 + fs^2), --force-width points for the largest |f| of all the
    frames rendered;
  - the walls (solid) and the periodic cell's outline (dashed).
The view is the same for all the frames rendered (the union of their extents), so an MP4 does
not jump. DIR (default RUN_DIR/render) gets frame_<N>.png (N the frame's number, 6 digits),
render.json (per frame: time, step, file; the field and its range; the largest |f|; the pixel
transform px = x0 + sx * x, py = y0 - sy * y from the top-left corner, the one the picture was
drawn with) and, for --all with ffmpeg, render.mp4 (H.264, --fps frames per second).
A run whose summary.json says "valid": false is marked INVALID in every frame, and a failed run
(failure.json) FAILED.

Exit 2 (a message naming the key, nothing written): RUN_DIR not a directory or without frames,
--frame out of range, an unknown --color-by, an output that exists and is not a regular file
(DIR itself: not a directory or a symbolic link), a frame file VTK cannot read.
Needs Debian's python3-matplotlib and python3-vtk9 (run with /usr/bin/python3.11).
"""
import glob
import json
import math
import os
import re
import shutil
import stat
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np

# matplotlib and VTK are imported once the command line and the outputs have passed (a refusal
# answers in a fraction of a second: docs/exit-codes.md, an input error before any real work).
matplotlib = plt = EllipseCollection = LineCollection = None


def import_matplotlib():
    global matplotlib, plt, EllipseCollection, LineCollection
    import matplotlib as mpl

    mpl.use("Agg")  # files only, no display
    import matplotlib.patches  # noqa: F401
    import matplotlib.pyplot as pyplot
    from matplotlib.collections import EllipseCollection as ellipses, LineCollection as segments

    matplotlib, plt, EllipseCollection, LineCollection = mpl, pyplot, ellipses, segments

DATASETS = ("elements", "grains", "contacts", "boundary")
# field -> (grains array, label with unit); vectors are shown by their magnitude.
FIELDS = {
    "speed": ("velocity", "speed |v| (m/s)"),
    "velocity": ("velocity", "speed |v| (m/s)"),
    "velocity_fluctuation": ("velocity_fluctuation", "|v - L x| (m/s)"),
    "spin": ("spin", "spin ω (rad/s)"),
    "orientation": ("orientation", "orientation θ (rad)"),
    "displacement": ("displacement", "|displacement| (m)"),
    "force": ("force", "|force| (N/m)"),
    "torque": ("torque", "torque (N m/m)"),
    "mass": ("mass", "mass (kg/m)"),
    "area": ("area", "area (m²)"),
    "type": ("type", "grain type"),
    "grain": ("grain", "grain index"),
    "none": (None, ""),
}
CATEGORICAL = ("type", "grain")
NONE_COLOUR = "#4e79a7"  # every grain, --color-by none
BAD_COLOUR = "#ff00ff"  # a grain whose field is NaN or infinite (a failed run's last frame)
CONTACT_COLOUR = "#111111"
DPI = 100


def refuse(path, key, why):
    print(f"clump2d: error: {path}: key '{key}': {why}", file=sys.stderr)
    sys.exit(2)


def node_kind(mode):
    for test, name in ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISFIFO, "a named pipe"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory")):
        if test(mode):
            return name
    return "not a regular file"


def refuse_non_regular(path):
    """As plot_run.py: savefig and ffmpeg open the path and write through it, so a device, pipe or
    link named like an output would be written into (docs/exit-codes.md: an output replaces only
    a regular file)."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    if not stat.S_ISREG(mode):
        refuse(path, "--out", f"output is {node_kind(mode)}: an output replaces only a regular file")


def output_dir(out):
    try:
        mode = os.lstat(out).st_mode
    except FileNotFoundError:
        os.makedirs(out)
        return
    if not stat.S_ISDIR(mode):
        refuse(out, "--out", f"output directory is {node_kind(mode)}, not a directory")


def write_atomic(path, write):
    """write(tmp) then a rename onto `path`, checked just before (an interrupted render leaves no
    half-written PNG under the frame's name)."""
    refuse_non_regular(path)
    tmp = f"{path}.tmp.{os.getpid()}{os.path.splitext(path)[1]}"
    try:
        write(tmp)
        refuse_non_regular(path)
        os.replace(tmp, path)
    finally:
        if os.path.lexists(tmp):
            os.remove(tmp)


def write_text(path, text):
    with open(path, "w") as f:
        f.write(text)


# ---- frames of a run ----

def frame_list(run):
    """[(time, step or None, {dataset: path})], in time order."""
    pvds = {d: os.path.join(run, f"vtk_{d}.pvd") for d in DATASETS}
    if all(os.path.isfile(p) for p in pvds.values()):
        per = {}
        for d, p in pvds.items():
            try:
                sets = ET.parse(p).getroot().find("Collection").findall("DataSet")
                per[d] = [(float(s.get("timestep")), os.path.join(run, s.get("file"))) for s in sets]
            except (ET.ParseError, AttributeError, TypeError, ValueError) as e:
                refuse(p, "run_dir", f"not a readable .pvd collection ({e})")
        n = len(per["grains"])
        if any(len(v) != n for v in per.values()):
            refuse(run, "run_dir", "its four vtk_*.pvd collections list different numbers of frames")
        frames = []
        for k in range(n):
            files = {d: per[d][k][1] for d in DATASETS}
            m = re.search(r"_(\d+)\.vtp$", files["grains"])
            frames.append((per["grains"][k][0], int(m.group(1)) if m else None, files))
        return frames
    frames = []
    for el in glob.glob(os.path.join(run, "snapshot_*_elements.vtp")):
        stem = el[:-len("elements.vtp")]
        m = re.match(r"snapshot_(\d+)_", os.path.basename(el))
        frames.append((int(m.group(1)) if m else 0, None, {d: stem + d + ".vtp" for d in DATASETS}))
    frames.sort(key=lambda f: f[0])
    # A snapshot's time is its FieldData TimeValue (read when the frame is loaded).
    return [(None, None, files) for _, _, files in frames]


def read_vtp(path):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

    if not os.path.isfile(path):
        refuse(path, "run_dir", "frame file missing")
    reader = vtkXMLPolyDataReader()
    errors = []
    reader.AddObserver("ErrorEvent", lambda *a: errors.append(1))
    reader.GetExecutive().AddObserver("ErrorEvent", lambda *a: errors.append(1))
    reader.SetFileName(path)
    reader.Update()
    data = reader.GetOutput()
    if errors or data is None:
        refuse(path, "run_dir", "VTK cannot read this frame")

    def arrays(where):
        out = {}
        for i in range(where.GetNumberOfArrays()):
            a = where.GetArray(i)
            if a is not None:
                out[a.GetName()] = vtk_to_numpy(a)
        return out

    pts = vtk_to_numpy(data.GetPoints().GetData())[:, :2] if data.GetNumberOfPoints() else np.zeros((0, 2))
    lines = []
    if data.GetNumberOfLines():
        conn = vtk_to_numpy(data.GetLines().GetConnectivityArray())
        offs = vtk_to_numpy(data.GetLines().GetOffsetsArray())
        lines = [conn[offs[i]:offs[i + 1]] for i in range(len(offs) - 1)]
    tv = data.GetFieldData().GetArray("TimeValue")
    return {"points": pts, "lines": lines, "point": arrays(data.GetPointData()), "cell": arrays(data.GetCellData()),
            "time": tv.GetValue(0) if tv is not None else None}


def load_frame(entry):
    time, step, files = entry
    f = {d: read_vtp(files[d]) for d in DATASETS}
    f["time"] = time if time is not None else f["grains"]["time"]
    f["step"] = step
    return f


def grain_values(frame, field):
    array = FIELDS[field][0]
    if array is None:
        return None
    v = frame["grains"]["point"].get(array)
    if v is None:
        refuse(field, "--color-by", f"the frame has no grains array '{array}'")
    v = np.asarray(v, dtype=float)
    return np.linalg.norm(v, axis=1) if v.ndim == 2 else v


def contact_force(frame):
    c = frame["contacts"]["cell"]
    if "fn" not in c:
        return np.zeros(0)
    return np.hypot(c["fn"], c.get("fs", np.zeros_like(c["fn"])))


def extent(frame):
    """(xmin, xmax, ymin, ymax) of the elements, the cell outline and the walls' middles (m)."""
    el = frame["elements"]
    xs, ys = [], []
    if len(el["points"]):
        r = el["point"]["radius"]
        xs += [np.min(el["points"][:, 0] - r), np.max(el["points"][:, 0] + r)]
        ys += [np.min(el["points"][:, 1] - r), np.max(el["points"][:, 1] + r)]
    b = frame["boundary"]
    for k, ids in enumerate(b["lines"]):
        p = b["points"][ids]
        if b["cell"]["wall"][k] < 0:
            xs += list(p[:, 0])
            ys += list(p[:, 1])
        else:
            mid = 0.5 * (p[0] + p[-1])  # the wall's foot nearest the assembly's centre
            xs.append(mid[0])
            ys.append(mid[1])
    if not xs:
        return (-1.0, 1.0, -1.0, 1.0)
    return (min(xs), max(xs), min(ys), max(ys))


# ---- drawing ----

def draw(frame, view, scale, out_png, verdict):
    """One frame into out_png; returns the pixel transform the picture was drawn with."""
    (x0, x1, y0, y1), field = view["box"], view["field"]
    f_max, force_width, width = view["f_max"], view["force_width"], view["width"]
    aspect = (y1 - y0) / max(x1 - x0, 1e-300)
    bar = FIELDS[field][0] is not None and field not in CATEGORICAL
    ax_w = 0.84 if bar else 0.62 if field == "type" else 0.96  # room for the colour bar or the types' legend
    height = max(200, int(round(width * ax_w * aspect / 0.92)))
    fig = plt.figure(figsize=(width / DPI, height / DPI), dpi=DPI)
    fig.patch.set_facecolor("white")
    ax = fig.add_axes([0.02, 0.04, ax_w, 0.92])
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box", anchor="C")
    ax.set_axis_off()
    el = frame["elements"]
    grains = el["point"].get("grain", np.zeros(len(el["points"]), dtype=int)).astype(int)
    values = grain_values(frame, field)
    legend = {}
    if values is None:
        colours = [NONE_COLOUR] * len(grains)
    elif field in CATEGORICAL:
        cmap = plt.get_cmap("tab10")
        colours = [cmap(int(values[g]) % 10) if np.isfinite(values[g]) else BAD_COLOUR for g in grains]
        if field == "type":
            legend = {int(v): cmap(int(v) % 10) for v in values if np.isfinite(v)}
    else:
        colours = scale.to_rgba(values[grains])  # a non-finite value: the colour map's "bad" colour
    d = 2.0 * el["point"]["radius"] if len(grains) else np.zeros(0)
    ax.add_collection(EllipseCollection(d, d, np.zeros(len(d)), units="xy", offsets=el["points"],
                                        offset_transform=ax.transData, facecolors=colours, edgecolors="none", zorder=1))
    b = frame["boundary"]
    for k, ids in enumerate(b["lines"]):
        p = b["points"][ids]
        cell = b["cell"]["wall"][k] < 0
        ax.plot(p[:, 0], p[:, 1], "--" if cell else "-", color="black", lw=1.0 if cell else 2.0, zorder=2)
    c = frame["contacts"]
    force = contact_force(frame)
    if len(c["lines"]) and f_max > 0:
        segs = [c["points"][ids] for ids in c["lines"]]
        # Width in points ∝ |f| (the largest |f| of the frames rendered: force_width points).
        ax.add_collection(LineCollection(segs, linewidths=force_width * force / f_max, colors=CONTACT_COLOUR,
                                         capstyle="butt", zorder=3))
    t = frame["time"]
    text = f"t = {t:.6g} s" if t is not None else ""
    if frame["step"] is not None:
        text += f", step {frame['step']}"
    fig.text(0.02, 0.985, text, ha="left", va="top", fontsize=9)
    bad = int((~np.isfinite(values)).sum()) if values is not None else 0
    if bad:
        text += f"; {bad} grains with a non-finite {field} (magenta)"
    if legend:
        names = view["type_names"]
        handles = [matplotlib.patches.Patch(color=c, label=names.get(k, f"type {k}") if k >= 0 else "hand-made grain")
                   for k, c in sorted(legend.items())[:10]]
        if len(legend) > 10:
            handles.append(matplotlib.patches.Patch(color="white", label=f"... {len(legend)} types: colours repeat every 10"))
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    if verdict:
        fig.text(0.5, 0.5, verdict, ha="center", va="center", fontsize=40, color="red", alpha=0.35, rotation=25,
                 weight="bold")
    if bar:
        cax = fig.add_axes([0.88, 0.15, 0.025, 0.7])
        cb = fig.colorbar(scale, cax=cax)
        cb.set_label(FIELDS[field][1], fontsize=8)
        cb.ax.tick_params(labelsize=7)
    fig.canvas.draw()
    # data -> pixels from the top-left corner of the PNG (matplotlib counts from the bottom).
    (px0, py0), (px1, py1) = ax.transData.transform([(0.0, 0.0), (1.0, 1.0)])
    transform = {"x0": px0, "sx": px1 - px0, "y0": height - py0, "sy": py1 - py0, "width": width, "height": height}
    write_atomic(out_png, lambda tmp: fig.savefig(tmp, dpi=DPI, format="png"))
    plt.close(fig)
    return transform


def verdict_of(run):
    """(watermark, summary): a failed or invalid run must not pass for a result on a slide."""
    try:
        with open(os.path.join(run, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        summary = {}
    if not isinstance(summary, dict):
        summary = {}
    if os.path.isfile(os.path.join(run, "failure.json")):
        return "FAILED RUN", summary
    return ("" if summary.get("valid", True) is True else "INVALID RESULT"), summary


def parse(argv):
    opts = {"run": None, "frame": None, "all": False, "list": False, "out": None, "color_by": "speed", "width": 1000,
            "force_width": 4.0, "fps": 10, "mp4": True}
    takes = {"--frame": ("frame", int), "--out": ("out", str), "--color-by": ("color_by", str),
             "--width": ("width", int), "--force-width": ("force_width", float), "--fps": ("fps", int)}
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in takes:
            key, kind = takes[a]
            if i + 1 >= len(argv):
                refuse(a, a, "needs a value")
            try:
                opts[key] = kind(argv[i + 1])
            except ValueError:
                refuse(argv[i + 1], a, f"not a{'n integer' if kind is int else ' number'}")
            i += 2
        elif a in ("--all", "--list", "--no-mp4"):
            opts[{"--all": "all", "--list": "list", "--no-mp4": "mp4"}[a]] = a != "--no-mp4"
            i += 1
        elif opts["run"] is None and not a.startswith("--"):
            opts["run"], i = a, i + 1
        else:
            refuse(a, "render", "unknown argument")
    if opts["run"] is None:
        raise SystemExit(__doc__)
    if sum([opts["frame"] is not None, opts["all"], opts["list"]]) != 1:
        refuse(opts["run"], "--frame", "give one of --frame N, --all or --list")
    if opts["color_by"] not in FIELDS:
        refuse(opts["color_by"], "--color-by", "unknown field; one of " + ", ".join(FIELDS))
    if not 100 <= opts["width"] <= 10000:
        refuse(opts["width"], "--width", "outside [100, 10000] pixels")
    if not (math.isfinite(opts["force_width"]) and 0 < opts["force_width"] <= 50):
        refuse(opts["force_width"], "--force-width", "outside (0, 50] points")
    if not 1 <= opts["fps"] <= 120:
        refuse(opts["fps"], "--fps", "outside [1, 120] frames per second")
    return opts


def ranges(frames, field):
    """The colour range of the field and the largest contact force over the frames (one scale)."""
    lo, hi, f_max, box = math.inf, -math.inf, 0.0, None
    for f in frames:
        v = grain_values(f, field)
        if v is not None and len(v):
            finite = v[np.isfinite(v)]
            if len(finite):
                lo, hi = min(lo, float(finite.min())), max(hi, float(finite.max()))
        force = contact_force(f)
        if len(force):
            f_max = max(f_max, float(np.nanmax(force)) if np.isfinite(force).any() else 0.0)
        e = extent(f)
        box = e if box is None else (min(box[0], e[0]), max(box[1], e[1]), min(box[2], e[2]), max(box[3], e[3]))
    if not lo <= hi:
        lo, hi = 0.0, 1.0
    if hi == lo:
        hi = lo + (abs(lo) if lo else 1.0)
    x0, x1, y0, y1 = box
    pad = 0.04 * max(x1 - x0, y1 - y0, 1e-12)
    return (lo, hi), f_max, (x0 - pad, x1 + pad, y0 - pad, y1 + pad)


def make_mp4(out, n, fps):
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg is None:
        print("render: ffmpeg not found: frames only, no MP4 (Debian 12: apt-get install ffmpeg)", file=sys.stderr)
        return None
    mp4 = os.path.join(out, "render.mp4")

    def encode(tmp):
        # yuv420p needs even sizes; the pad adds at most one white row or column.
        cmd = [ffmpeg, "-y", "-loglevel", "error", "-framerate", str(fps), "-i", os.path.join(out, "frame_%06d.png"),
               "-frames:v", str(n), "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white", "-c:v", "libx264",
               "-pix_fmt", "yuv420p", tmp]
        subprocess.run(cmd, check=True, stdin=subprocess.DEVNULL)

    try:
        write_atomic(mp4, encode)
    except subprocess.CalledProcessError as e:
        print(f"clump2d: error: {mp4}: ffmpeg failed ({e.returncode})", file=sys.stderr)
        sys.exit(5)
    return mp4


def main(argv):
    o = parse(argv)
    run = o["run"]
    if not os.path.isdir(run):
        refuse(run, "run_dir", "not a directory")
    entries = frame_list(run)
    if not entries:
        refuse(run, "run_dir", "no frames: neither vtk_*.pvd collections ([scene] vtk_interval) nor snapshot_*.vtp files")
    if o["list"]:
        for k, (t, step, files) in enumerate(entries):
            print(f"{k}\t{'' if t is None else repr(t)}\t{'' if step is None else step}\t{files['grains']}")
        return
    if o["frame"] is not None and not 0 <= o["frame"] < len(entries):
        refuse(o["frame"], "--frame", f"out of range: the run has {len(entries)} frames, 0 .. {len(entries) - 1}")
    picked = list(range(len(entries))) if o["all"] else [o["frame"]]
    out = o["out"] or os.path.join(run, "render")
    names = [os.path.join(out, f"frame_{k:06d}.png") for k in picked] + [os.path.join(out, "render.json")]
    if o["all"] and o["mp4"]:
        names.append(os.path.join(out, "render.mp4"))
    if os.path.lexists(out):
        output_dir(out)
        for p in names:  # all refused before anything is drawn
            refuse_non_regular(p)
    frames = [load_frame(entries[k]) for k in picked]
    import_matplotlib()
    (lo, hi), f_max, box = ranges(frames, o["color_by"])
    output_dir(out)
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad(BAD_COLOUR)
    scale = matplotlib.cm.ScalarMappable(norm=matplotlib.colors.Normalize(lo, hi), cmap=cmap)
    verdict, summary = verdict_of(run)
    view = {"box": box, "field": o["color_by"], "range": (lo, hi), "f_max": f_max, "force_width": o["force_width"],
            "width": o["width"], "type_names": dict(enumerate(summary.get("grain_types", [])))}
    listing = []
    transform = None
    for k, f in zip(picked, frames):
        png = os.path.join(out, f"frame_{k:06d}.png")
        transform = draw(f, view, scale, png, verdict)
        listing.append({"frame": k, "time": f["time"], "step": f["step"], "png": os.path.basename(png),
                        "grains": len(f["grains"]["points"]), "contacts": len(f["contacts"]["lines"])})
        print(png)
    mp4 = make_mp4(out, len(picked), o["fps"]) if o["all"] and o["mp4"] and len(picked) >= 2 else None
    record = {"run": os.path.abspath(run), "field": o["color_by"], "field_label": FIELDS[o["color_by"]][1],
              "range": [lo, hi], "colormap": "tab10" if o["color_by"] in CATEGORICAL else "viridis",
              "none_colour": NONE_COLOUR, "bad_colour": BAD_COLOUR, "contact_colour": CONTACT_COLOUR, "force_max": f_max,
              "force_width_pt": o["force_width"], "dpi": DPI, "view_m": list(box), "pixel_transform": transform,
              "verdict": verdict or "valid", "frames": listing, "mp4": os.path.basename(mp4) if mp4 else None}
    write_atomic(os.path.join(out, "render.json"), lambda tmp: write_text(tmp, json.dumps(record, indent=1) + "\n"))
    if mp4:
        print(mp4)


if __name__ == "__main__":
    main(sys.argv[1:])
