#!/usr/bin/env python3
"""Examples that work as shipped (issue 33 item 6): every scene under cases/ that README.md or
docs/*.md names either runs to a valid result or says in its first line why it cannot.

usage: check_examples.py CLUMP2D_BINARY SOURCE_DIR WORK_DIR

The rule, per scene file named as cases/....toml in the README or the docs:
  - its first line is a comment;
  - a first line "# INVALID by design (exit 4): REASON" declares that the run ends invalid; the
    run must then exit 4 with its invalid_reasons filled (the declaration must stay true);
  - otherwise `clump2d run SCENE` must exit 0 with "valid": true in summary.json.
Scenes that another ctest already runs to the same check are not run twice (COVERED); the first
line rule still applies to them. The runs go two at a time; ~30 s CPU in all, of which
cases/biaxial/circular.toml is 26 s.
"""
import json
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

# Scene -> the ctest that runs it and requires a valid result.
COVERED = {
    "cases/biaxial/default.toml": "biaxial_default_main_job",
    "cases/biaxial/from_image.toml": "shapes_from_image_example",
}
INVALID_LINE = re.compile(r"^# INVALID by design \(exit 4\): (.{20,})$")
# A cases/ path not inside another path (validation/yade/cases/... is not the repository's cases/).
NAMED = re.compile(r"(?<![\w./-])cases/[\w./-]+?\.toml")


def named_scenes(source):
    docs = [os.path.join(source, "README.md")]
    docs += sorted(os.path.join(source, "docs", f) for f in os.listdir(os.path.join(source, "docs")) if f.endswith(".md"))
    found = {}
    for doc in docs:
        for m in NAMED.finditer(open(doc, encoding="utf-8").read()):
            found.setdefault(m.group(0), os.path.relpath(doc, source))
    return found


def run_one(clump2d, source, work, scene, expect_invalid):
    out = os.path.join(work, scene.replace("/", "_")[:-5])
    p = subprocess.run([clump2d, "run", scene, "--out", out, "--quiet"], cwd=source, capture_output=True, text=True,
                       timeout=600)
    try:
        summary = json.load(open(os.path.join(out, "summary.json")))
    except (OSError, ValueError):
        summary = {}
    if expect_invalid:
        ok = p.returncode == 4 and summary.get("valid") is False and summary.get("invalid_reasons")
        return ok, f"exit {p.returncode} (4), invalid_reasons {summary.get('invalid_reasons')}"
    ok = p.returncode == 0 and summary.get("valid") is True
    return ok, f"exit {p.returncode} (0), valid {summary.get('valid')}" + ("" if ok else " " + p.stderr.strip()[-300:])


def main(argv):
    clump2d, source, work = argv[1], argv[2], argv[3]
    os.makedirs(work, exist_ok=True)
    failed = []
    jobs = []
    scenes = named_scenes(source)
    for scene, doc in sorted(scenes.items()):
        path = os.path.join(source, scene)
        if not os.path.isfile(path):
            failed.append(f"{scene} (named in {doc}): no such file")
            continue
        first = open(path, encoding="utf-8").readline().rstrip("\n")
        if not first.startswith("#"):
            failed.append(f"{scene}: the first line is not a comment saying what the scene is")
            continue
        expect_invalid = bool(INVALID_LINE.match(first))
        if "INVALID" in first and not expect_invalid:
            failed.append(f"{scene}: first line names INVALID but not as '# INVALID by design (exit 4): REASON'")
            continue
        if scene in COVERED:
            print(f"ok   {scene}: run to a valid result by ctest {COVERED[scene]}")
            continue
        jobs.append((scene, expect_invalid))
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda j: (j, run_one(clump2d, source, work, *j)), jobs))
    for (scene, expect_invalid), (ok, text) in results:
        what = "ends invalid as its first line says" if expect_invalid else "valid result"
        print(("ok   " if ok else "FAIL ") + f"{scene}: {what}: {text}")
        if not ok:
            failed.append(scene)
    for f in failed:
        print("FAIL " + f)
    print(f"{len(scenes)} scenes named in README.md and docs/*.md")
    if failed:
        return 1
    print("check_examples: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
