#!/usr/bin/python3.11
"""`clump2d render` (validation/render_run.py) looked at pixel by pixel (ctest cli_render):
  - a stack of three discs on a floor and a spinning dimer beside it: every element is drawn
    where the frame's .vtp says, in its grain's colour (--color-by grain: tab10 by grain index;
    --color-by spin: viridis over render.json's range), the background is white away from
    grains and lines, and each contact line is as wide as its force says (|f| / max |f| x
    --force-width points, measured across the line at its midpoint);
  - --list numbers the frames; a PNG is written atomically under frame_<N>.png;
  - a periodic biaxial run, --all: every frame drawn (grains where the state says), and an MP4
    with as many frames when ffmpeg is installed.

    test_render.py CLUMP2D_BINARY SOURCE_DIR SCRATCH_DIR
"""
import json
import math
import pathlib
import shutil
import subprocess
import sys

import matplotlib
import matplotlib.image
import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

binary, source, scratch = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
shutil.rmtree(scratch, ignore_errors=True)
scratch.mkdir(parents=True)
failures = []


def check(name, ok, detail=""):
    print("%-70s %s %s" % (name, "ok" if ok else "FAILED", detail), flush=True)
    if not ok:
        failures.append(name)


STACK = """
[scene]
name = "render_stack"
density = 1000.0
steps = 4000
dt = 2e-5
output_interval = 1000
vtk_interval = 2000

[[wall]]
name = "floor"
point = [0.0, 0.0]
normal = [0.0, 1.0]

[[grain]]
elements = [[0.10, 0.0201, 0.02]]
[[grain]]
elements = [[0.10, 0.0603, 0.02]]
[[grain]]
elements = [[0.10, 0.1005, 0.02]]
[[grain]]   # a dimer beside the stack, spinning, touching nothing
elements = [[0.25, 0.08, 0.015], [0.28, 0.08, 0.015]]
spin = 3.0
[[engine]]
type = "verlet_collider"
[[engine]]
type = "linear_spring"
kn = 1e6
ks = 1e6
mu = 0.3
[[engine]]
type = "gravity"
acceleration = [0.0, -9.81]
[[engine]]
type = "local_damping"
lambda = 0.7
[[engine]]
type = "leapfrog"
"""


def clump2d(*args):
    r = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
    return r


def read_vtp(path):
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    d = reader.GetOutput()
    pts = vtk_to_numpy(d.GetPoints().GetData())[:, :2] if d.GetNumberOfPoints() else np.zeros((0, 2))
    arrays = {}
    for where in (d.GetPointData(), d.GetCellData()):
        for i in range(where.GetNumberOfArrays()):
            arrays[where.GetArrayName(i)] = vtk_to_numpy(where.GetArray(i))
    lines = []
    if d.GetNumberOfLines():
        conn, offs = vtk_to_numpy(d.GetLines().GetConnectivityArray()), vtk_to_numpy(d.GetLines().GetOffsetsArray())
        lines = [pts[conn[offs[i]:offs[i + 1]]] for i in range(len(offs) - 1)]
    return pts, arrays, lines


def frame_state(run, step):
    name = "%012d.vtp" % step
    el, ea, _ = read_vtp(run / "vtk" / ("elements_" + name))
    gr, ga, _ = read_vtp(run / "vtk" / ("grains_" + name))
    _, ca, contacts = read_vtp(run / "vtk" / ("contacts_" + name))
    _, _, boundary = read_vtp(run / "vtk" / ("boundary_" + name))
    return {"centres": el, "radius": ea["radius"], "grain": ea["grain"].astype(int), "grains": ga,
            "contacts": contacts, "force": np.hypot(ca["fn"], ca["fs"]) if len(contacts) else np.zeros(0),
            "boundary": boundary}


def to_pixels(t, xy):
    xy = np.asarray(xy, dtype=float)
    return np.stack([t["x0"] + t["sx"] * xy[..., 0], t["y0"] - t["sy"] * xy[..., 1]], axis=-1)


def segment_distance(p, a, b):
    """Distance (px) from points p (n, 2) to the segment a-b."""
    ab = b - a
    L2 = max(float(ab @ ab), 1e-12)
    s = np.clip(((p - a) @ ab) / L2, 0.0, 1.0)
    return np.linalg.norm(p - (a + s[:, None] * ab), axis=1)


def pixel(img, p):
    x, y = int(math.floor(p[0])), int(math.floor(p[1]))
    return img[y, x, :3]


def grains_where_the_state_says(label, img, record, state, expected_colour):
    """Samples every 4 px of the view: inside an element (3 px in from its rim, 6 px from any
    line) it is the grain's colour; outside every element (3 px out) and 6 px from every line it
    is the white background."""
    t = record["pixel_transform"]
    x0, x1, y0, y1 = record["view_m"]
    (px0, py1), (px1, py0) = to_pixels(t, [(x0, y0), (x1, y1)])
    xs, ys = np.meshgrid(np.arange(math.ceil(px0) + 2, math.floor(px1) - 2, 4.0),
                         np.arange(math.ceil(py0) + 2, math.floor(py1) - 2, 4.0))
    p = np.stack([xs.ravel(), ys.ravel()], axis=1) + 0.5  # pixel centres
    centres, radius = to_pixels(t, state["centres"]), state["radius"] * t["sx"]
    near_line = np.zeros(len(p), dtype=bool)
    for seg in state["contacts"] + state["boundary"]:
        sp = to_pixels(t, seg)
        for a, b in zip(sp[:-1], sp[1:]):
            near_line |= segment_distance(p, a, b) < 6.0
    dist = np.linalg.norm(p[:, None, :] - centres[None, :, :], axis=2) - radius[None, :]
    inside = (dist < -3.0) & ~near_line[:, None]
    outside = (dist > 3.0).all(axis=1) & ~near_line
    wrong_in, wrong_out, n_in = [], [], 0
    for k in range(len(p)):
        got = pixel(img, p[k])
        els = np.nonzero(inside[k])[0]
        if len(els):
            n_in += 1
            want = np.array(expected_colour(state["grain"][els[0]]))
            if np.abs(got - want).max() > 3.5 / 255:
                wrong_in.append((tuple(p[k]), tuple(np.round(got * 255)), tuple(np.round(want * 255))))
        elif outside[k] and np.abs(got - 1.0).max() > 3.5 / 255:
            wrong_out.append((tuple(p[k]), tuple(np.round(got * 255))))
    check("%s: %d samples inside elements, each its grain's colour" % (label, n_in), n_in > 20 and not wrong_in,
          str(wrong_in[:3]))
    check("%s: %d samples off the grains and lines, all background" % (label, int(outside.sum())),
          outside.sum() > 100 and not wrong_out, str(wrong_out[:3]))


def line_width_px(img, a, b):
    """Width (px) of the dark run across the segment a-b at its midpoint."""
    mid, d = 0.5 * (a + b), (b - a) / np.linalg.norm(b - a)
    n = np.array([-d[1], d[0]])
    dark = []
    for s in np.arange(-15.0, 15.0, 0.25):
        q = mid + s * n
        dark.append(pixel(img, q).max() < 0.25)
    return 0.25 * sum(dark)


# ---- the stack ----
(scratch / "stack.toml").write_text(STACK)
run = scratch / "stack"
r = clump2d("run", scratch / "stack.toml", "--out", run, "--quiet")
check("the stack runs", r.returncode == 0)
r = clump2d("render", run, "--list")
rows = [line.split("\t") for line in r.stdout.strip().splitlines()]
check("--list: 3 frames (steps 0, 2000, 4000)", r.returncode == 0 and [row[2] for row in rows] == ["0", "2000", "4000"],
      r.stdout)

out = scratch / "stack_grain"
r = clump2d("render", run, "--frame", 2, "--out", out, "--color-by", "grain")
record = json.loads((out / "render.json").read_text())
png = out / "frame_000002.png"
check("--frame 2: frame_000002.png and render.json, nothing else", r.returncode == 0 and
      sorted(p.name for p in out.iterdir()) == ["frame_000002.png", "render.json"])
img = matplotlib.image.imread(png)
t = record["pixel_transform"]
check("PNG size = render.json's", img.shape[:2] == (t["height"], t["width"]), str(img.shape))
check("the picture is not empty (not all one colour)", len(np.unique(img[..., :3].reshape(-1, 3), axis=0)) > 10)
state = frame_state(run, 4000)
tab10 = matplotlib.colormaps["tab10"]
grains_where_the_state_says("stack, --color-by grain", img, record, state, lambda g: tab10(g % 10)[:3])

# Contact lines: the floor-disc, disc-disc contacts carry 3 : 2 : 1 of the weight.
px_per_pt = record["dpi"] / 72.0
widths = []
for seg, f in zip(state["contacts"], state["force"]):
    a, b = to_pixels(t, seg)
    want = record["force_width_pt"] * f / record["force_max"] * px_per_pt
    widths.append((line_width_px(img, a, b), want))
check("%d contact lines, each |f| / max |f| x %g pt wide (+-1.25 px)" % (len(widths), record["force_width_pt"]),
      len(widths) == 3 and all(abs(got - want) <= 1.25 for got, want in widths),
      ", ".join("%.2f px (want %.2f)" % w for w in widths))
check("the widths order as the forces", [w[0] for w in sorted(widths, key=lambda w: w[1])] ==
      sorted(w[0] for w in widths))

out = scratch / "stack_spin"
r = clump2d("render", run, "--frame", 2, "--out", out, "--color-by", "spin")
record = json.loads((out / "render.json").read_text())
img = matplotlib.image.imread(out / "frame_000002.png")
spin = state["grains"]["spin"]
lo, hi = record["range"]
viridis = matplotlib.colormaps["viridis"]
check("--color-by spin: range = the frame's spins", r.returncode == 0 and lo == spin.min() and hi == spin.max(),
      "%s vs %s" % (record["range"], (spin.min(), spin.max())))
grains_where_the_state_says("stack, --color-by spin", img, record, state,
                            lambda g: viridis((spin[g] - lo) / (hi - lo))[:3])

# ---- a periodic biaxial run, every frame, MP4 ----
run = scratch / "biaxial"
r = clump2d("run", source / "tests" / "reference" / "scenes" / "biaxial_periodic.toml", "--out", run, "--quiet")
check("the periodic biaxial run", r.returncode == 0)
out = scratch / "biaxial_all"
r = clump2d("render", run, "--all", "--out", out, "--color-by", "none", "--width", 500)
record = json.loads((out / "render.json").read_text())
steps = [f["step"] for f in record["frames"]]
check("--all: a PNG per frame", r.returncode == 0 and len(steps) == 4 and
      all((out / f["png"]).is_file() for f in record["frames"]), str(steps))
none = matplotlib.colors.to_rgb(record["none_colour"])
for f in record["frames"]:
    grains_where_the_state_says("biaxial frame %d (step %d)" % (f["frame"], f["step"]),
                                matplotlib.image.imread(out / f["png"]), record, frame_state(run, f["step"]),
                                lambda g: none)
if shutil.which("ffmpeg") and shutil.which("ffprobe"):
    probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                            "stream=nb_read_frames,codec_name", "-of", "json", str(out / "render.mp4")],
                           capture_output=True, text=True)
    stream = json.loads(probe.stdout or "{}").get("streams", [{}])[0]
    check("--all: render.mp4, H.264, one video frame per PNG", record["mp4"] == "render.mp4" and
          stream.get("codec_name") == "h264" and stream.get("nb_read_frames") == str(len(steps)), str(stream))
else:
    print("ffmpeg not installed: the MP4 is not checked")

if failures:
    print("render: FAILED: " + ", ".join(failures))
    sys.exit(1)
print("render: ok")
