#!/usr/bin/env python3
"""Grain outlines from an image: threshold, separation of touching grains, tracing.

Run by `clump2d shapes from-image` (under Debian's /usr/bin/python3.11) and imported by the Python
module's `clump2d.shapes_from_image`; it writes the traced outlines, trace.json and the overlay
picture into OUT. The per-grain report (grains.csv: area, d_eq, elongation, Wadell roundness,
convexity, Powers class) is computed afterwards by the library's own shape metrics
(standalone/shapes/grain_report.cpp), so the numbers are those of `clump2d shapes measure`.

Method (scikit-image 0.19 and OpenCV 4.6, Debian python3-skimage / python3-opencv):
  1. the image is read as grey (cv2.imread, 8 or 16 bit; colour is converted to grey);
  2. threshold: Otsu's (skimage.filters.threshold_otsu) unless --threshold T (in the image's grey
     levels) is given; the grain phase is `dark`, `bright`, or `auto` (the phase that covers less of
     the image border: grains lie inside a background that surrounds them); holes are filled;
  3. touching grains are separated by a watershed (skimage.segmentation.watershed) of the negated
     Euclidean distance transform, seeded by its h-maxima: a component is split where its distance
     map has two maxima, each deeper than --split-depth x the component's largest inscribed radius
     above the saddle between them (default 0.5: two discs of radius R are split while their neck's
     half-width is below R / 2, centres more than 1.73 R apart; lower values also split single
     grains at a waist, which on the shipped example made 41 grains of 40);
  4. each grain's outline is the 0.5 iso-line of its mask (marching squares,
     skimage.measure.find_contours; sub-pixel, so a disc of radius R px keeps its area within a few
     px), smoothed (Gaussian sigma 1 px) and simplified within 0.1 px (skimage.measure.approximate_polygon); grains cut by the image
     border and grains under --min-area-px are left out and counted.
Coordinates: x to the right, y up (image row 0 at the top), in mm, origin at the image's bottom-left.
Exit 2 (with one line naming the file or option) on bad input; nothing is written then.
"""
import argparse
import json
import math
import os
import stat
import sys
import tempfile

MAX_IMAGE_BYTES = 256 * 1024 * 1024  # a larger file is refused before it is read
MAX_PIXELS = 64 * 1024 * 1024         # 8k x 8k: beyond this the distance transform and watershed need GBs
SMOOTH_PX = 1.0                       # Gaussian sigma of the mask before tracing, px
SIMPLIFY_PX = 0.1                     # Douglas-Peucker tolerance of the traced outline, px
MAX_GRAINS = 1000                     # one [[assembly.shape]] entry each at most (the scene's limit)


class TraceError(ValueError):
    """Bad input: file, option and reason, printed as the CLI prints an InputError."""

    def __init__(self, file, key, reason):
        self.file, self.key, self.reason = file, key, reason
        super().__init__(f"{file}: key '{key}': {reason}" if file else f"key '{key}': {reason}")


def _missing_libraries():
    missing = []
    for name, package in (("cv2", "python3-opencv"), ("skimage", "python3-skimage"), ("scipy", "python3-scipy")):
        try:
            __import__(name)
        except ImportError:
            missing.append(f"{name} (Debian {package})")
    return missing


def _check_input(path):
    """A regular file of bounded size: a FIFO would block the read, a device would be read forever."""
    try:
        st = os.stat(path)
    except OSError as e:
        raise TraceError(path, "image", f"cannot be read: {e.strerror}")
    if not stat.S_ISREG(st.st_mode):
        raise TraceError(path, "image", "not a regular file (a directory, device, pipe or socket)")
    if st.st_size == 0:
        raise TraceError(path, "image", "empty file")
    if st.st_size > MAX_IMAGE_BYTES:
        raise TraceError(path, "image", f"{st.st_size} bytes, more than the limit of {MAX_IMAGE_BYTES}")


def output_refusal(path):
    """'' when path may be written (absent, or a regular file that is not a link): the rule of
    standalone/core/output_target.hpp, since os.replace would replace a device, pipe or link."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return ""
    if stat.S_ISLNK(mode):
        return "is a symbolic link"
    if not stat.S_ISREG(mode):
        return "is not a regular file (a device, pipe, socket or directory)"
    return ""


def _check_out_dir(out):
    try:
        mode = os.lstat(out).st_mode
    except FileNotFoundError:
        return
    if stat.S_ISLNK(mode) or not stat.S_ISDIR(mode):
        raise TraceError(out, "--out", "exists and is not a directory (a file, link, device or pipe): give a directory")


def write_atomic(path, data):
    """A temporary file in the same directory, then a rename over the (checked) target."""
    refusal = output_refusal(path)
    if refusal:
        raise TraceError(path, "--out", f"output {refusal}: an output replaces only a regular file")
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path) or ".", prefix=".tmp_", suffix=os.path.basename(path))
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it 0600; an output gets the usual mode
        with os.fdopen(fd, "wb") as f:
            f.write(data if isinstance(data, bytes) else data.encode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def read_grey(path):
    import cv2
    import numpy as np
    _check_input(path)
    raw = np.fromfile(path, dtype=np.uint8)
    img = cv2.imdecode(raw, cv2.IMREAD_ANYDEPTH | cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise TraceError(path, "image", "not an image OpenCV can read (PNG, TIFF, JPEG, BMP, PGM, ...)")
    if img.size > MAX_PIXELS:
        raise TraceError(path, "image", f"{img.shape[1]} x {img.shape[0]} pixels, more than {MAX_PIXELS}")
    if img.shape[0] < 8 or img.shape[1] < 8:
        raise TraceError(path, "image", f"{img.shape[1]} x {img.shape[0]} pixels: too small to hold a grain")
    return img


def grain_mask(img, image_path, threshold, phase):
    """The binary grain mask, the threshold used and how, and the grain phase chosen."""
    import numpy as np
    from scipy import ndimage
    from skimage.filters import threshold_otsu
    lo, hi = float(img.min()), float(img.max())
    if threshold is None:
        if lo == hi:
            raise TraceError(image_path, "--threshold", f"the image is uniform (every pixel {lo:g}): no grains to find")
        t, how = float(threshold_otsu(img)), "otsu"
    else:
        if not math.isfinite(threshold):
            raise TraceError(image_path, "--threshold", f"{threshold} is not a finite grey level")
        t, how = float(threshold), "given"
    bright = img > t
    if phase == "auto":
        border = np.concatenate([bright[0, :], bright[-1, :], bright[:, 0], bright[:, -1]])
        phase = "dark" if border.mean() > 0.5 else "bright"
    mask = bright if phase == "bright" else ~bright
    mask = ndimage.binary_fill_holes(mask)
    if not mask.any():
        raise TraceError(image_path, "--threshold", f"no {phase} pixels at threshold {t:g} (grey levels {lo:g} to {hi:g}): no grains")
    if mask.all():
        raise TraceError(image_path, "--threshold", f"every pixel is {phase} at threshold {t:g}: no background, no grain outline")
    return mask, t, how, phase


def split_grains(mask, split_depth):
    """Watershed labels: each connected component split at saddles deeper than split_depth x its
    largest inscribed radius (px) below its distance maxima (at least 1 px, the noise of a
    pixel staircase)."""
    import numpy as np
    from scipy import ndimage
    from skimage.morphology import h_maxima
    from skimage.segmentation import watershed
    dist = ndimage.distance_transform_edt(mask)
    components, n = ndimage.label(mask)
    markers = np.zeros(mask.shape, dtype=np.int32)
    next_label = 1
    for k, box in enumerate(ndimage.find_objects(components), start=1):
        sub = np.where(components[box] == k, dist[box], 0.0)
        h = max(1.0, split_depth * float(sub.max()))
        # 8-connected: h_maxima marks a plateau of equal distance that may run diagonally, and
        # 4-connected labels made two seeds of it (one grain of the example split in two).
        peaks, m = ndimage.label(h_maxima(sub, h) & (sub > 0), structure=np.ones((3, 3)))
        region = markers[box]
        region[peaks > 0] = peaks[peaks > 0] + next_label - 1
        next_label += m
    return watershed(-dist, markers, mask=mask), dist


def outline_of(region_mask):
    """The 0.5 iso-line of a grain mask (row, col), smoothed (Gaussian sigma 1 px) and simplified within 0.1 px; None if degenerate."""
    import numpy as np
    from skimage.measure import approximate_polygon, find_contours
    from scipy import ndimage
    # The mask smoothed over SMOOTH_PX before its 0.5 iso-line is taken: a pixel staircase is a
    # row of 90-degree corners that the roundness method would count (a traced disc of radius
    # 40 px read 0.22); the blur rounds true corners by about a pixel only.
    padded = ndimage.gaussian_filter(np.pad(region_mask.astype(float), 4), SMOOTH_PX)
    contours = find_contours(padded, 0.5)
    if not contours:
        return None
    ring = max(contours, key=len) - 4.0  # the outer boundary; holes were filled
    ring = approximate_polygon(ring, tolerance=SIMPLIFY_PX)
    if len(ring) > 1 and np.allclose(ring[0], ring[-1]):
        ring = ring[:-1]
    return ring if len(ring) >= 3 else None


def ring_area(xy):
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float((x * (y.take(range(1, len(y) + 1), mode="wrap")) - x.take(range(1, len(x) + 1), mode="wrap") * y).sum())


def overlay_png(img, grains, height):
    """The image in grey with each traced outline in colour and its number."""
    import cv2
    import numpy as np
    grey = img.astype(np.float64)
    span = grey.max() - grey.min()
    grey = ((grey - grey.min()) / span * 255.0 if span > 0 else grey * 0).astype(np.uint8)
    scale = max(1, 800 // max(img.shape))  # small images are drawn larger
    pic = cv2.cvtColor(cv2.resize(grey, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST), cv2.COLOR_GRAY2BGR)
    for g in grains:
        pts = np.round(np.column_stack([g["ring_px"][:, 1], g["ring_px"][:, 0]]) * scale + (scale - 1) / 2).astype(np.int32)
        cv2.polylines(pic, [pts], True, (0, 0, 230), max(1, scale // 2), lineType=cv2.LINE_AA)
        cy, cx = g["centroid_px"]
        cv2.putText(pic, str(g["id"]), (int(cx * scale) - 6, int(cy * scale) + 5), cv2.FONT_HERSHEY_SIMPLEX,
                    0.4, (0, 160, 0), 1, cv2.LINE_AA)
    ok, data = cv2.imencode(".png", pic, [cv2.IMWRITE_PNG_COMPRESSION, 9])
    if not ok:
        raise RuntimeError("cv2.imencode failed")
    return data.tobytes()


def check_options(pixel_size_mm, split_depth, min_area_px, grain):
    if not (isinstance(pixel_size_mm, float) and math.isfinite(pixel_size_mm) and 1e-6 <= pixel_size_mm <= 100.0):
        raise TraceError("", "--pixel-size", f"{pixel_size_mm} mm is not in [1e-6, 100] mm (1 nm to 0.1 m per pixel)")
    if not (math.isfinite(split_depth) and 0.0 < split_depth < 1.0):
        raise TraceError("", "--split-depth", f"{split_depth} is not in (0, 1)")
    if not (min_area_px >= 3):
        raise TraceError("", "--min-area-px", f"{min_area_px} is below 3 pixels (no outline)")
    if grain not in ("auto", "dark", "bright"):
        raise TraceError("", "--grain", f"'{grain}' is not one of auto, dark, bright")


def trace(image, out, pixel_size_mm, threshold=None, grain="auto", split_depth=0.5, min_area_px=30, prefix="grain"):
    """Traces IMAGE into OUT (outlines <prefix>_NNN.csv in mm, trace.json, overlay.png) and returns
    the manifest (a dict). Raises TraceError on bad input before anything is written."""
    import numpy as np
    from scipy import ndimage
    missing = _missing_libraries()
    if missing:
        raise TraceError("", "from-image", "missing Python libraries: " + ", ".join(missing) +
                         " (apt-get install python3-opencv python3-skimage; scripts/setup.sh installs them)")
    try:
        pixel_size_mm, split_depth, min_area_px = float(pixel_size_mm), float(split_depth), int(min_area_px)
    except (TypeError, ValueError):
        raise TraceError("", "--pixel-size", "pixel size, split depth and minimum area must be numbers")
    check_options(pixel_size_mm, split_depth, min_area_px, grain)
    _check_out_dir(out)
    img = read_grey(image)
    mask, t, how, phase = grain_mask(img, image, threshold, grain)
    labels, dist = split_grains(mask, split_depth)
    height, width = img.shape
    grains, cut, small = [], 0, 0
    for k, box in enumerate(ndimage.find_objects(labels), start=1):
        if box is None:
            continue
        region = labels[box] == k
        area_px = int(region.sum())
        if box[0].start == 0 or box[1].start == 0 or box[0].stop == height or box[1].stop == width:
            cut += 1
            continue
        if area_px < min_area_px:
            small += 1
            continue
        ring = outline_of(region)
        if ring is None:
            small += 1
            continue
        ring = ring + np.array([box[0].start, box[1].start], dtype=float)
        cy, cx = ndimage.center_of_mass(region)
        grains.append({"ring_px": ring, "area_px": area_px, "centroid_px": (cy + box[0].start, cx + box[1].start),
                       "inscribed_radius_px": float(dist[box][region].max())})
    if not grains:
        raise TraceError(image, "image", f"no whole grain found ({cut} cut by the image border, {small} under "
                         f"--min-area-px {min_area_px}; threshold {t:g} ({how}), grain phase {phase})")
    if len(grains) > MAX_GRAINS:
        raise TraceError(image, "image", f"{len(grains)} grains, more than {MAX_GRAINS} (crop the image)")
    files = {"trace.json": None, "overlay.png": None}
    for i, g in enumerate(grains, start=1):
        g["id"] = i
        g["file"] = f"{prefix}_{i:03d}.csv"
        files[g["file"]] = None
    os.makedirs(out, exist_ok=True)
    for name in files:
        refusal = output_refusal(os.path.join(out, name))
        if refusal:
            raise TraceError(os.path.join(out, name), "--out", f"output {refusal}: an output replaces only a regular file")
    for g in grains:
        # x right, y up, in mm, from the image's bottom-left corner; counter-clockwise.
        xy = np.column_stack([g["ring_px"][:, 1] + 0.5, height - (g["ring_px"][:, 0] + 0.5)]) * pixel_size_mm
        if ring_area(xy) < 0:
            xy = xy[::-1]
        text = [f"# grain {g['id']} traced from {os.path.basename(image)} by clump2d shapes from-image; "
                f"pixel {pixel_size_mm:.9g} mm; {g['area_px']} px", "x_mm,y_mm"]
        text += [f"{x:.6f},{y:.6f}" for x, y in xy]
        write_atomic(os.path.join(out, g["file"]), "\n".join(text) + "\n")
    manifest = {
        "image": image, "width_px": width, "height_px": height,
        "pixel_size_mm": pixel_size_mm, "units": "mm", "threshold": t, "threshold_method": how,
        "grain_phase": phase, "split_depth": split_depth, "min_area_px": min_area_px,
        "grains_cut_by_border": cut, "grains_below_min_area": small,
        "grains": [{"id": g["id"], "file": g["file"], "area_px": g["area_px"],
                    "centroid_x_mm": (g["centroid_px"][1] + 0.5) * pixel_size_mm,
                    "centroid_y_mm": (height - g["centroid_px"][0] - 0.5) * pixel_size_mm,
                    "inscribed_radius_px": g["inscribed_radius_px"]} for g in grains],
    }
    write_atomic(os.path.join(out, "overlay.png"), overlay_png(img, grains, height))
    write_atomic(os.path.join(out, "trace.json"), json.dumps(manifest, indent=1) + "\n")
    return manifest


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("image")
    p.add_argument("--out", required=True)
    p.add_argument("--pixel-size-mm", type=float, required=True)
    p.add_argument("--threshold", type=float, default=None)
    p.add_argument("--grain", default="auto")
    p.add_argument("--split-depth", type=float, default=0.5)
    p.add_argument("--min-area-px", type=int, default=30)
    a = p.parse_args(argv[1:])
    try:
        m = trace(a.image, a.out, a.pixel_size_mm, a.threshold, a.grain, a.split_depth, a.min_area_px)
    except TraceError as e:
        print(f"clump2d: error: {e}", file=sys.stderr)
        return 2
    print(f"traced {len(m['grains'])} grains from {a.image} ({m['width_px']} x {m['height_px']} px, "
          f"{m['pixel_size_mm']:g} mm per pixel): threshold {m['threshold']:g} ({m['threshold_method']}), "
          f"grain phase {m['grain_phase']}; left out: {m['grains_cut_by_border']} cut by the border, "
          f"{m['grains_below_min_area']} under {m['min_area_px']} px")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
