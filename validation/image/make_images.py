#!/usr/bin/env python3
"""Images of grains made by the project, for `clump2d shapes from-image`.

  make_images.py synthetic OUT.png   known shapes (tests/python/test_from_image.py): dark on white,
                                     at 0.05 mm per pixel: a disc of radius 40 px, a square of side
                                     70 px, an ellipse 50 x 25 px, and two discs of radius 30 px
                                     whose centres are 54 px apart (touching, to be separated)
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
        # Most grains apart, one in four allowed to touch a neighbour (overlap of a few px).
        touching = rng.uniform() < 0.25
        ok = True
        for c, rr in placed:
            gap = np.linalg.norm(centre - c) - (radius + rr)
            if gap < (-0.12 * min(radius, rr) if touching else 6.0):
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


def main(argv):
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
