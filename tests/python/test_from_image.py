#!/usr/bin/env python3
"""`clump2d shapes from-image` and clump2d.shapes_from_image (issue 33 item 1).

usage: test_from_image.py CLUMP2D_BINARY WORK_DIR [MODULE_DIR]

Known shapes (validation/image/make_images.py synthetic, 0.05 mm per pixel), measured by the
library's metrics on the traced outlines; tolerances (stated, from the pixel resolution):
  disc r = 40 px: area within 1 % of pi r^2, roundness >= 0.9 (true 1), elongation < 1.05;
  square 70 px: area within 2 % of 70^2 px, roundness < 0.2 (true 0; the 1 px blur rounds corners);
  ellipse 50 x 25 px: area within 2 % of pi (a + 1/2)(b + 1/2) (the pixels cv2.ellipse fills), elongation 2 within 5 %, roundness 0.5 within 0.12
    (Wadell of an ellipse: tip radius b^2/a over inscribed radius b = b/a);
  two discs r = 30 px, centres 54 px apart: two grains, each area within 3 % of pi r^2 minus half
    their lens, centroids within 1.5 px of the discs' centres shifted away from the lens.
Then the hostile rows: each exits 2 with a line naming the file or option, writes nothing, and
leaves the FIFO or link as it was (all made inside WORK_DIR; never the machine's own devices).
"""
import json
import math
import os
import shutil
import stat
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "validation", "image"))
import make_images  # noqa: E402

PX = 0.05  # mm per pixel
FAILED = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAILED.append(what)


def run(clump2d, *args, timeout=120, env=None):
    p = subprocess.run([clump2d, "shapes", "from-image", *args], capture_output=True, text=True, timeout=timeout,
                       env=env)
    return p.returncode, p.stdout + p.stderr


def rows(out):
    with open(os.path.join(out, "grains.csv")) as f:
        lines = [line for line in f if not line.startswith("#")]
    head = lines[0].strip().split(",")
    return [dict(zip(head, line.strip().split(","))) for line in lines[1:]]


def nearest(grains, x_px, y_px, height):
    return min(grains, key=lambda g: (float(g["centroid_x_mm"]) / PX - x_px) ** 2 +
               (height - float(g["centroid_y_mm"]) / PX - y_px) ** 2)


def known_shapes(grains):
    S = make_images.SYNTHETIC
    height = S["size"][1]
    check(len(grains) == 5, f"synthetic: 5 grains traced (got {len(grains)})")
    d = nearest(grains, *S["disc"]["centre"], height)
    a_disc = math.pi * S["disc"]["radius"] ** 2 * PX ** 2
    check(abs(float(d["area_mm2"]) / a_disc - 1) < 0.01, f"disc area {d['area_mm2']} mm2 within 1 % of {a_disc:.4f}")
    check(float(d["roundness"]) >= 0.9, f"disc roundness {d['roundness']} >= 0.9")
    check(float(d["elongation"]) < 1.05, f"disc elongation {d['elongation']} < 1.05")
    check(d["powers_class"] == "well rounded", f"disc Powers class '{d['powers_class']}' is well rounded")
    s = nearest(grains, *S["square"]["centre"], height)
    a_sq = S["square"]["side"] ** 2 * PX ** 2
    check(abs(float(s["area_mm2"]) / a_sq - 1) < 0.02, f"square area {s['area_mm2']} mm2 within 2 % of {a_sq:.4f}")
    check(float(s["roundness"]) < 0.2, f"square roundness {s['roundness']} < 0.2")
    e = nearest(grains, *S["ellipse"]["centre"], height)
    a, b = S["ellipse"]["axes"]
    a_el = math.pi * (a + 0.5) * (b + 0.5) * PX ** 2  # cv2.ellipse fills the pixels its boundary passes
    check(abs(float(e["area_mm2"]) / a_el - 1) < 0.02, f"ellipse area {e['area_mm2']} mm2 within 2 % of pi (a+1/2)(b+1/2) = {a_el:.4f}")
    check(abs(float(e["elongation"]) / (a / b) - 1) < 0.05, f"ellipse elongation {e['elongation']} within 5 % of {a / b}")
    check(abs(float(e["roundness"]) - b / a) < 0.12, f"ellipse roundness {e['roundness']} within 0.12 of {b / a}")
    r = S["pair"]["radius"]
    (x1, y1), (x2, y2) = S["pair"]["centres"]
    dist = math.hypot(x2 - x1, y2 - y1)
    lens = 2 * r * r * math.acos(dist / (2 * r)) - dist / 2 * math.sqrt(4 * r * r - dist * dist)
    a_half = (math.pi * r * r - lens / 2) * PX ** 2
    p1, p2 = nearest(grains, x1, y1, height), nearest(grains, x2, y2, height)
    check(p1 is not p2, "touching discs: separated into two grains")
    for p, (x, y), sign in ((p1, (x1, y1), -1), (p2, (x2, y2), 1)):
        check(abs(float(p["area_mm2"]) / a_half - 1) < 0.03, f"touching disc area {p['area_mm2']} within 3 % of {a_half:.4f}")
        # The lens given away moves the centroid away from the contact by lens/2 x its lever / area.
        cx = float(p["centroid_x_mm"]) / PX - 0.5  # x_mm is measured from the pixel's left edge
        check(abs(cx - x) < 1.5 + lens / 2 / (math.pi * r * r) * r, f"touching disc centroid x {cx:.1f} px near {x}")
        check(sign * (cx - x) > 0, "touching disc centroid moved away from the contact")


def hostile(clump2d, work, synthetic_png):
    h = os.path.join(work, "hostile")
    os.makedirs(h)

    def refused(name, args, must_name, env=None, keep=()):
        out = os.path.join(h, "out_" + name)
        code, text = run(clump2d, *args(out), timeout=60, env=env)
        written = os.path.exists(out) and sorted(os.listdir(out)) != sorted(keep)
        check(code == 2 and must_name in text and not written,
              f"hostile {name}: exit {code} (2), names '{must_name}', nothing written"
              + ("" if code == 2 else f"\n     {text.strip()[-300:]}"))

    def img(path):
        return lambda out: [path, "--pixel-size", "0.05mm", "--out", out]

    empty = os.path.join(h, "empty.png")
    open(empty, "wb").close()
    refused("empty_file", img(empty), "empty file")
    import cv2
    import numpy as np
    white = os.path.join(h, "white.png")
    cv2.imwrite(white, np.full((100, 100), 255, np.uint8))
    refused("all_white", img(white), "uniform")
    black_dot = os.path.join(h, "white_at_threshold.png")
    cv2.imwrite(black_dot, np.full((100, 100), 255, np.uint8))
    refused("all_white_given_threshold", lambda out: [black_dot, "--pixel-size", "0.05mm", "--threshold", "128",
                                                      "--grain", "dark", "--out", out], "no dark pixels")
    cut = os.path.join(h, "cut.png")  # one grain, cut by the border: no whole grain
    a = np.full((100, 100), 255, np.uint8)
    a[0:30, 0:30] = 0
    cv2.imwrite(cut, a)
    refused("grain_cut_by_border", img(cut), "no whole grain")
    for name, size, what in (("pixel_huge", "1km", "unknown unit"), ("pixel_huge_m", "1m", "outside"),
                             ("pixel_zero", "0mm", "positive"), ("pixel_negative", "-0.05mm", "positive"),
                             ("pixel_nan", "nan", "positive"), ("pixel_inf", "inf mm", "positive"),
                             ("pixel_no_number", "mm", "not a length")):
        refused(name, lambda out, s=size: [synthetic_png, "--pixel-size", s, "--out", out], "--pixel-size")
    refused("threshold_nan", lambda out: [synthetic_png, "--pixel-size", "0.05mm", "--threshold", "nan", "--out", out],
            "--threshold")
    text_file = os.path.join(h, "not_an_image.png")
    with open(text_file, "w") as f:
        f.write("this is not an image\n" * 10)
    refused("not_an_image", img(text_file), "not an image")
    refused("missing_image", img(os.path.join(h, "absent.png")), "absent.png")
    refused("directory_as_image", img(h), "image")
    fifo_in = os.path.join(h, "fifo_in.png")
    os.mkfifo(fifo_in)
    refused("fifo_input", img(fifo_in), "fifo_in.png")
    check(stat.S_ISFIFO(os.lstat(fifo_in).st_mode), "fifo input left a FIFO")
    fifo_out = os.path.join(h, "fifo_out")
    os.mkfifo(fifo_out)
    code, text = run(clump2d, synthetic_png, "--pixel-size", "0.05mm", "--out", fifo_out, timeout=60)
    check(code == 2 and "--out" in text and stat.S_ISFIFO(os.lstat(fifo_out).st_mode),
          f"hostile fifo_as_out_dir: exit {code} (2), names --out, the FIFO left as it was")
    for inner in ("overlay.png", "grains.csv", "trace.json"):
        d = os.path.join(h, "out_fifo_inside_" + inner.replace(".", "_"))
        os.makedirs(d)
        os.mkfifo(os.path.join(d, inner))
        code, text = run(clump2d, synthetic_png, "--pixel-size", "0.05mm", "--out", d, timeout=60)
        check(code == 2 and inner in text and os.listdir(d) == [inner] and stat.S_ISFIFO(os.lstat(os.path.join(d, inner)).st_mode),
              f"hostile fifo at OUT/{inner}: exit {code} (2), nothing written, FIFO kept")
    dangling = os.path.join(h, "dangling_out")
    os.symlink(os.path.join(h, "nowhere"), dangling)
    code, text = run(clump2d, synthetic_png, "--pixel-size", "0.05mm", "--out", dangling, timeout=60)
    check(code == 2 and "symbolic link" in text and os.path.islink(dangling) and not os.path.exists(os.path.join(h, "nowhere")),
          f"hostile dangling symlink as --out: exit {code} (2), link kept, nothing created")
    d = os.path.join(h, "out_dangling_inside")
    os.makedirs(d)
    os.symlink(os.path.join(h, "nowhere2"), os.path.join(d, "overlay.png"))
    code, text = run(clump2d, synthetic_png, "--pixel-size", "0.05mm", "--out", d, timeout=60)
    check(code == 2 and "symbolic link" in text and os.listdir(d) == ["overlay.png"] and not os.path.exists(os.path.join(h, "nowhere2")),
          f"hostile dangling symlink at OUT/overlay.png: exit {code} (2), nothing written")
    # Missing libraries: a cv2 that cannot be imported (PYTHONPATH shadows it) is named, exit 2.
    shadow = os.path.join(h, "shadow")
    os.makedirs(shadow)
    with open(os.path.join(shadow, "cv2.py"), "w") as f:
        f.write("raise ImportError('hidden by test_from_image.py')\n")
    refused("libraries_missing", img(synthetic_png), "python3-opencv", env=dict(os.environ, PYTHONPATH=shadow))


def python_route(module_dir, work, synthetic_png, cli_out):
    sys.path.insert(0, module_dir)
    import clump2d
    out = os.path.join(work, "python_out")
    m = clump2d.shapes_from_image(synthetic_png, "50um", out)
    cli = rows(cli_out)
    same = [(g["grain"], round(g["area_mm2"], 4), round(g["roundness"], 4)) for g in m["grains"]] == \
           [(int(r["grain"]), round(float(r["area_mm2"]), 4), round(float(r["roundness"]), 4)) for r in cli]
    check(same and m["threshold_method"] == "otsu", "python: shapes_from_image('50um') gives the CLI's grains.csv rows")
    try:
        clump2d.shapes_from_image(synthetic_png, "-1mm", os.path.join(work, "python_bad"))
        check(False, "python: a negative pixel size raises")
    except clump2d.InputError as e:
        check(e.key == "pixel_size" and not os.path.exists(os.path.join(work, "python_bad")),
              f"python: a negative pixel size raises InputError ({e})")
    white = os.path.join(work, "hostile", "white.png")
    try:
        clump2d.shapes_from_image(white, "0.05mm", os.path.join(work, "python_white"))
        check(False, "python: an all-white image raises")
    except clump2d.InputError as e:
        check("uniform" in str(e) and not os.path.exists(os.path.join(work, "python_white")),
              f"python: an all-white image raises InputError ({e})")


def main(argv):
    clump2d, work = argv[1], argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    png = os.path.join(work, "synthetic.png")
    import cv2
    cv2.imwrite(png, make_images.synthetic())
    out = os.path.join(work, "synthetic")
    code, text = run(clump2d, png, "--pixel-size", "0.05mm", "--out", out)
    print(text.strip())
    check(code == 0, f"synthetic: exit {code} (0)")
    if code == 0:
        known_shapes(rows(out))
        manifest = json.load(open(os.path.join(out, "trace.json")))
        check(manifest["threshold_method"] == "otsu" and manifest["grain_phase"] == "dark",
              "synthetic: Otsu threshold, dark grain phase chosen by auto")
        check(os.path.getsize(os.path.join(out, "overlay.png")) > 1000, "synthetic: overlay.png written")
        code2, _ = subprocess.run([clump2d, "shapes", "measure", os.path.join(out, "grain_001.csv")], capture_output=True,
                                  text=True).returncode, None
        check(code2 == 0, "the traced outline reads with clump2d shapes measure FILE")
    hostile(clump2d, work, png)
    if len(argv) > 3:
        python_route(argv[3], work, png, out)
    if FAILED:
        print(f"test_from_image: {len(FAILED)} failed")
        return 1
    print("test_from_image: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
