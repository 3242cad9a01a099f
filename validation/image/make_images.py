#!/usr/bin/env python3
"""Images of grains made by the project, for `clump2d shapes from-image`.

  make_images.py synthetic OUT.png   known shapes (tests/python/test_from_image.py): dark on white,
                                     at 0.05 mm per pixel: a disc of radius 40 px, a square of side
                                     70 px, an ellipse 50 x 25 px, and two discs of radius 30 px
                                     whose centres are 54 px apart (touching, to be separated)
  make_images.py scene TRACE_DIR OUT.toml   cases/biaxial/from_image.toml: a biaxial test of the
                                     outlines traced into TRACE_DIR, one [[assembly.shape]] each
  make_images.py sand OUT.png        the shipped example (cases/image/sand.png): ~40 irregular
                                     sand-like grains, some touching, on a lit background, with
                                     blur and noise as a microscope photograph has them

Both are deterministic (numpy's default_rng with a fixed seed). Debian python3-opencv and numpy.
"""
import math
import sys

import cv2
import numpy as np

# The synthetic image's shapes (centre col, row in px; sizes in px): the test reads these.
SYNTHETIC = {
    "size": (400, 300),  # width, height px
    "disc": {"centre": (70, 70), "radius": 40},
    "square": {"centre": (200, 70), "side": 70},
    "ellipse": {"centre": (320, 70), "axes": (50, 25)},
    "pair": {"centres": ((150, 210), (204, 210)), "radius": 30},
}


def synthetic():
    w, h = SYNTHETIC["size"]
    img = np.full((h, w), 255, np.uint8)
    d = SYNTHETIC["disc"]
    cv2.circle(img, d["centre"], d["radius"], 0, -1, lineType=cv2.LINE_8)
    s = SYNTHETIC["square"]
    c, half = s["centre"], s["side"] // 2
    img[c[1] - half:c[1] + half, c[0] - half:c[0] + half] = 0
    e = SYNTHETIC["ellipse"]
    cv2.ellipse(img, e["centre"], e["axes"], 0, 0, 360, 0, -1)
    for centre in SYNTHETIC["pair"]["centres"]:
        cv2.circle(img, centre, SYNTHETIC["pair"]["radius"], 0, -1)
    return img


def sand_grain(rng, radius):
    """A random star-shaped polygon: a few Fourier modes of the radius (elongation and lobes) plus
    a handful of flat facets cut by chords (the corners of a crushed grain)."""
    n = 180
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    r = np.ones(n)
    for k, amp in ((2, rng.uniform(0.05, 0.25)), (3, rng.uniform(0.0, 0.10)), (5, rng.uniform(0.0, 0.05))):
        r += amp * np.cos(k * t + rng.uniform(0, 2 * math.pi))
    pts = np.column_stack([r * np.cos(t), r * np.sin(t)]) * radius
    for _ in range(rng.integers(3, 7)):  # facets: clip against random half-planes near the rim
        a = rng.uniform(0, 2 * math.pi)
        normal = np.array([math.cos(a), math.sin(a)])
        limit = radius * rng.uniform(0.75, 0.95)
        proj = pts @ normal
        pts = pts - np.outer(np.maximum(proj - limit, 0.0), normal)
    return pts


def sand():
    rng = np.random.default_rng(20261225)
    w, h = 640, 480
    img = np.full((h, w), 200.0)
    img += 25.0 * np.linspace(-1, 1, w)[None, :]  # uneven lighting, left to right
    placed = []
    tries = 0
    while len(placed) < 40 and tries < 5000:
        tries += 1
        radius = rng.uniform(18, 36)
        centre = np.array([rng.uniform(radius + 6, w - radius - 6), rng.uniform(radius + 6, h - radius - 6)])
        # Most grains apart (a 6 px gap), one in four allowed to touch a neighbour: its bounding
        # circle may reach 8 % of the smaller radius into the other's, so the outlines meet in a neck.
        touching = rng.uniform() < 0.25
        ok = True
        for c, rr in placed:
            gap = np.linalg.norm(centre - c) - (radius + rr)
            if gap < (-0.08 * min(radius, rr) if touching else 6.0):
                ok = False
                break
        if not ok:
            continue
        placed.append((centre, radius))
        poly = sand_grain(rng, radius) @ np.array([[math.cos(a := rng.uniform(0, 6.3)), math.sin(a)],
                                                    [-math.sin(a), math.cos(a)]]) + centre
        shade = rng.uniform(40, 80)
        cv2.fillPoly(img, [np.round(poly * 8).astype(np.int32)], shade, lineType=cv2.LINE_AA, shift=3)
    img = cv2.GaussianBlur(img, (0, 0), 1.2)
    img += rng.normal(0.0, 6.0, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8)


SCENE_HEAD = """# Biaxial test of grains traced from an image: every outline of {trace}/ (traced from
# {image} by `clump2d shapes from-image {image} --pixel-size {pixel:g}mm --out {trace}`,
# docs/image.md) is one [[assembly.shape]] entry, in equal numbers; sizes from the default gsd (10-40 mm,
# the image's own sizes would be sizing = "native"); otherwise cases/biaxial/default.toml (periodic cell,
# the seed paper's Table 1 contact parameters, sigma0 = 1 MPa, mu = 0.5), {count} grains, shear to {shear:g} %.
# Written by: validation/image/make_images.py scene {trace} cases/biaxial/from_image.toml
#   clump2d run cases/biaxial/from_image.toml --out runs/from-image && clump2d plot runs/from-image
[scene]
name = "biaxial-from-image"
seed = 1
density = 2000.0
steps = 2000000          # cap; the protocol stops at shear_strain
output_interval = 500

[assembly]
count = {count}
solid_fraction = 0.6
fidelity = 0.05          # coarse decompositions (<= 6 circles, r >= 0.1 d_eq) keep dt and the run short
min_radius = 0.1
max_circles = 6
seed = 1
"""

SCENE_TAIL = """
[cell]
periodic = true

[[engine]]
type = "verlet_collider"

[[engine]]
type = "linear_spring"
kn = 2.45e9              # N/m per m of thickness (paper Table 1)
ks = 2.45e9
mu = 0.5

[[engine]]
type = "biaxial_protocol"
boundary = "periodic"
compact_rate = 10.0      # 1/s
compact_p = 2e5          # Pa
compact_mu = 0.0         # frictionless compaction for a dense packing
equilibrate_unbalanced = 0.01
allow_unjammed_equilibrium = true
sigma0 = 1e6             # Pa
consolidate_tolerance = 0.01
shear_rate = 0.5         # 1/s
shear_strain = {strain:g}

[[engine]]
type = "local_damping"
lambda = 0.3

[[engine]]
type = "leapfrog"

[[engine]]
type = "critical_timestep"
safety = 0.5
interval = 1000
"""


def scene(trace_dir, count=120, shear=0.1):
    import json
    import os
    m = json.load(open(os.path.join(trace_dir, "trace.json")))
    text = SCENE_HEAD.format(trace=trace_dir, image=m["image"], pixel=m["pixel_size_mm"], count=count, shear=shear * 100)
    n = len(m["grains"])
    for k, g in enumerate(m["grains"]):
        # Fractions that sum to 1 exactly enough (1e-9): the last entry takes the remainder.
        fraction = 1.0 - (n - 1) * round(1.0 / n, 12) if k == n - 1 else round(1.0 / n, 12)
        text += f"""
[[assembly.shape]]
outline = "{os.path.join(trace_dir, g['file'])}"
units = "mm"
fraction = {fraction:.12g}
"""
    return text + SCENE_TAIL.format(strain=shear)


def main(argv):
    if len(argv) == 4 and argv[1] == "scene":
        with open(argv[3], "w") as f:
            f.write(scene(argv[2]))
        return 0
    if len(argv) != 3 or argv[1] not in ("synthetic", "sand"):
        print(__doc__, file=sys.stderr)
        return 2
    img = synthetic() if argv[1] == "synthetic" else sand()
    if not cv2.imwrite(argv[2], img):
        print(f"make_images.py: cannot write {argv[2]}", file=sys.stderr)
        return 5
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
