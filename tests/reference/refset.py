#!/usr/bin/env python3
"""The reference set: short scenes over every engine, boundary and output, compared bit for bit
with their stored outputs (tests/reference/README.md).

  python3 tests/reference/refset.py check --clump2d build/bin/clump2d        # ctest reference_set
  python3 tests/reference/refset.py regenerate --clump2d build/bin/clump2d   # after a deliberate change
  python3 tests/reference/refset.py list                                     # the runs and what each covers

check exits 0 when every file of every run has its reference's SHA-256 (after the normalisation of
refset_compare.VOLATILE_KEYS), 1 when something differs (each difference named: run, file, and
the row/column of a CSV, the key of a JSON, the arrays of a VTK file), 2 on a usage error.
Stdlib only (Debian's python3).
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

sys.dont_write_bytecode = True  # ctest runs this from the source tree: leave no __pycache__ in it
import refset_compare as rc  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
SCENES = HERE / "scenes"
RUNS = HERE / "runs.toml"
MANIFEST = HERE / "manifest.json"
EXPECTED = HERE / "expected"
FORMAT = "clump2d-refset-1"
# Text files up to this size are stored whole under expected/ (so that a difference can be named
# by row, column or key); larger text files and every binary file (.state, .vtp) by hash only.
STORE_LIMIT = 64 * 1024
REGENERATE_HINT = ("if the change is deliberate: python3 tests/reference/refset.py regenerate --clump2d CLUMP2D, "
                   "and say in the commit message which outputs changed and why")


def load_runs():
    with open(RUNS, "rb") as f:
        runs = tomllib.load(f)["run"]
    names = [r["name"] for r in runs]
    if len(set(names)) != len(names):
        sys.exit("refset: %s: duplicate run names" % RUNS)
    return runs


def select(runs, only):
    """The runs named in `only` (all if empty) and the earlier runs they need."""
    if not only:
        return runs, {r["name"] for r in runs}
    by_name = {r["name"]: r for r in runs}
    unknown = [n for n in only if n not in by_name]
    if unknown:
        sys.exit("refset: unknown run(s) %s; `refset.py list` names them" % ", ".join(unknown))
    wanted, stack = set(), list(only)
    while stack:
        name = stack.pop()
        if name not in wanted:
            wanted.add(name)
            stack.extend(by_name[name].get("needs", []))
    return [r for r in runs if r["name"] in wanted], set(only)


def command_line(run, clump2d, threads):
    name, kind = run["name"], run["command"]
    args = [a.replace("{out}", name).replace("{repo}", str(REPO)) for a in run.get("args", [])]
    if kind == "run":
        cmd = [clump2d, "run", run["scene"], "--out", name, "--quiet"] + args
        n = threads or run.get("threads", 1)
        if n != 1:
            cmd += ["--threads", str(n)]
        return cmd
    if kind == "export":
        return [clump2d, "export", run["scene"], "--out", name + "/export.json"] + args
    if kind == "shapes":
        return [clump2d, "shapes"] + args
    sys.exit("refset: run %s: unknown command '%s'" % (name, kind))


def environment(threaded):
    env = dict(os.environ)
    for var in ("CLUMP2D_THREADS", "CLUMP2D_MIN_PARALLEL_ITEMS", "OMP_NUM_THREADS"):
        env.pop(var, None)
    env["CLUMP2D_DATA_DIR"] = str(REPO)  # relative data paths resolve against this repository
    env["OMP_WAIT_POLICY"] = "PASSIVE"   # idle threads sleep: the machine is shared
    if threaded:
        # Below this many items the threaded loops run serially (default 65536, more than these
        # scenes have): 1 makes a --threads run take the threaded paths.
        env["CLUMP2D_MIN_PARALLEL_ITEMS"] = "1"
    return env


def execute(runs, clump2d, work, threads):
    """Run every entry in `work`; return {name: {"exit", "stderr", "seconds", "files": {rel: (entry, bytes)}}}."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    for scene in SCENES.glob("*.toml"):
        shutil.copyfile(scene, work / scene.name)
    results = {}
    for run in runs:
        out = work / run["name"]
        out.mkdir()
        cmd = command_line(run, clump2d, threads)
        threaded = "--threads" in cmd
        start = time.monotonic()
        proc = subprocess.run(cmd, cwd=work, env=environment(threaded), capture_output=True, text=True)
        seconds = time.monotonic() - start
        files = {}
        for path in sorted(p for p in out.rglob("*") if p.is_file()):
            rel = path.relative_to(out).as_posix()
            data = rc.normalise(rel, path.read_bytes(), work, REPO)
            files[rel] = (rc.describe(rel, data), data)
        results[run["name"]] = {"exit": proc.returncode, "stderr": proc.stderr, "seconds": seconds, "files": files}
        print("  %-34s exit %d  %3d files  %5.2f s" % (run["name"], proc.returncode, len(files), seconds), flush=True)
    return results


def coverage_gaps(clump2d, runs):
    """Engines that `clump2d help` lists and no scene of the set uses, and biaxial_protocol
    boundaries no scene sets: a new engine or boundary needs a run here."""
    def help_text(*args):
        return subprocess.run([clump2d, "help", *args], capture_output=True, text=True, env=environment(False)).stdout

    texts = {r["scene"]: (SCENES / r["scene"]).read_text() for r in runs if "scene" in r}
    everything = "\n".join(texts.values())
    gaps = []
    for engine in re.findall(r"^  ([a-z0-9_]+) \[", help_text(), flags=re.MULTILINE):
        if not re.search(r'^type\s*=\s*"%s"' % engine, everything, flags=re.MULTILINE):
            gaps.append("engine '%s' (clump2d help) is in no scene of the reference set" % engine)
    choices = re.search(r"^  boundary \(string.*one of: (.*)$", help_text("biaxial_protocol"), flags=re.MULTILINE)
    for boundary in choices.group(1).split() if choices else []:
        if not any('type = "biaxial_protocol"' in s and re.search(r'^boundary\s*=\s*"%s"' % boundary, s, flags=re.MULTILINE)
                   for s in texts.values()):
            gaps.append("biaxial_protocol boundary '%s' is set in no scene of the reference set" % boundary)
    return ["coverage: %s; add a run (tests/reference/README.md, Adding a run)" % g for g in gaps]


def load_manifest():
    if not MANIFEST.exists():
        return {"format": FORMAT, "runs": {}}
    with open(MANIFEST) as f:
        manifest = json.load(f)
    if manifest.get("format") != FORMAT:
        sys.exit("refset: %s: format %s, this script reads %s" % (MANIFEST, manifest.get("format"), FORMAT))
    return manifest


def stored_bytes(name, rel, entry):
    """The stored reference file, or None if only its hash is kept."""
    if not entry.get("stored"):
        return None
    path = EXPECTED / entry["stored"]
    if not path.exists():
        return None
    data = path.read_bytes()
    return data if rc.sha256(data) == entry["sha256"] else None


def compare_run(name, ref, new):
    """Lines naming every difference of one run against its reference."""
    out = []
    if ref is None:
        return ["%s: a new run, not in the reference" % name]
    if new["exit"] != ref["exit"]:
        tail = new["stderr"].strip().splitlines()[-3:]
        out.append("%s: exit code %d, the reference %d (stderr: %s)" % (name, new["exit"], ref["exit"], " | ".join(tail)))
    for rel in ref["files"]:
        if rel not in new["files"]:
            out.append("%s/%s: missing (the reference has it)" % (name, rel))
    for rel, (entry, data) in new["files"].items():
        ref_entry = ref["files"].get(rel)
        if ref_entry is None:
            out.append("%s/%s: a new file, not in the reference" % (name, rel))
        elif ref_entry["sha256"] != entry["sha256"]:
            ref_data = stored_bytes(name, rel, ref_entry)
            for line in rc.explain(rel, ref_entry, ref_data, entry, data):
                out.append("%s/%s: %s" % (name, rel, line))
        elif ref_entry.get("stored") and stored_bytes(name, rel, ref_entry) is None:
            out.append("%s/%s: the stored reference file is missing or edited (its hash is not the manifest's)" % (name, rel))
    return out


def compare(manifest, runs, results, compared):
    """Difference lines of every compared run, each run's block headed by its scene and command."""
    lines, count = [], 0
    for run in runs:
        name = run["name"]
        if name not in compared or name not in results:
            continue
        found = compare_run(name, manifest["runs"].get(name), results[name])
        if found:
            count += len({line.split(":")[0] for line in found})  # files (or the run) that differ
            scene = "scenes/%s, " % run["scene"] if "scene" in run else ""
            cmd = " ".join(command_line(run, "clump2d", None)).replace(str(REPO), rc.REPO_PLACEHOLDER)
            lines.append("%s: %s`%s`" % (name, scene, cmd))
            lines += found
    return lines, count


def normalisation_rules():
    return {
        "keys": {f: keys for f, keys in rc.VOLATILE_KEYS.items()},
        "replaced_by": json.loads(rc.NORMALISED),
        "paths": "absolute paths of the work directory and of the repository, in every text file, "
                 "become %s and %s" % (rc.WORK_PLACEHOLDER, rc.REPO_PLACEHOLDER),
        "not_compared": "nothing else: every file a run leaves is compared",
    }


def write_reference(manifest, runs, results, compared):
    """Replace the reference of the runs in `compared` by `results`; the other runs keep theirs.
    expected/ is rewritten whole, each stored content once: a file whose bytes an earlier run
    stored points at that copy (series.columns.json is the same in every run)."""
    old = {}  # (run, rel) -> bytes of the reference files that are kept
    for run in runs:
        name = run["name"]
        if name in compared:
            res = results[name]
            if res["exit"] != run["exit"]:
                sys.exit("refset: run %s ended with exit %d, runs.toml expects %d; nothing regenerated (stderr: %s)"
                         % (name, res["exit"], run["exit"], res["stderr"].strip()[-400:]))
            if not res["files"]:
                sys.exit("refset: run %s wrote no file; nothing regenerated" % name)
        else:
            for rel, entry in manifest["runs"].get(name, {}).get("files", {}).items():
                data = stored_bytes(name, rel, entry)
                if data is not None:
                    old[(name, rel)] = data
    shutil.rmtree(EXPECTED, ignore_errors=True)
    where = {}  # sha256 -> path under expected/
    runs_out = {}
    for run in runs:
        name = run["name"]
        if name in compared:
            items = [(rel, dict(entry), data) for rel, (entry, data) in results[name]["files"].items()]
            record = {"command": command_line(run, "clump2d", None), "exit": results[name]["exit"],
                      "covers": run.get("covers", "")}
        elif name in manifest["runs"]:
            record = {k: v for k, v in manifest["runs"][name].items() if k != "files"}
            items = [(rel, dict(entry), old.get((name, rel))) for rel, entry in manifest["runs"][name]["files"].items()]
        else:
            continue
        files = {}
        for rel, entry, data in items:
            entry.pop("stored", None)
            if data is not None and not rc.is_binary(rel) and len(data) <= STORE_LIMIT:
                if entry["sha256"] not in where:
                    where[entry["sha256"]] = "%s/%s" % (name, rel)
                    path = EXPECTED / name / rel
                    path.parent.mkdir(parents=True, exist_ok=True)
                    path.write_bytes(data)
                entry["stored"] = where[entry["sha256"]]
            files[rel] = entry
        record["files"] = files
        runs_out[name] = record
    manifest = {
        "format": FORMAT,
        "about": "Generated by `python3 tests/reference/refset.py regenerate`; do not edit. "
                 "tests/reference/README.md says what it holds and when to regenerate.",
        "normalised": normalisation_rules(),
        "store_limit_bytes": STORE_LIMIT,
        "runs": runs_out,
    }
    with open(MANIFEST, "w") as f:
        json.dump(manifest, f, indent=1)
        f.write("\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("action", choices=("check", "regenerate", "list"))
    parser.add_argument("--clump2d", help="the clump2d binary (check, regenerate)")
    parser.add_argument("--work", help="work directory (emptied first; default a temporary directory, removed after)")
    parser.add_argument("--threads", type=int, default=None,
                        help="run every `run` entry with this many threads instead of its own (check: the same reference holds)")
    parser.add_argument("--only", default="", help="comma-separated run names (and the runs they need)")
    parser.add_argument("--keep", action="store_true", help="keep the temporary work directory")
    a = parser.parse_args()
    runs = load_runs()
    if a.action == "list":
        for run in runs:
            print("%-34s %s" % (run["name"], run.get("covers", "")))
        return 0
    if not a.clump2d:
        parser.error("--clump2d is required for %s" % a.action)
    clump2d = str(Path(a.clump2d).resolve())
    if not os.access(clump2d, os.X_OK):
        parser.error("--clump2d %s: not an executable" % a.clump2d)
    if a.action == "regenerate" and a.threads:
        parser.error("regenerate runs every entry with its own thread count (no --threads)")
    selected, compared = select(runs, [n for n in a.only.split(",") if n])
    work = Path(a.work).resolve() if a.work else Path(tempfile.mkdtemp(prefix="clump2d-refset-"))
    start = time.monotonic()
    print("refset: %d runs in %s" % (len(selected), work), flush=True)
    try:
        results = execute(selected, clump2d, work, a.threads)
    finally:
        if not a.work and not a.keep:
            shutil.rmtree(work, ignore_errors=True)
    seconds = time.monotonic() - start
    manifest = load_manifest()
    lines, ndiff = compare(manifest, selected, results, compared)
    gaps = [] if a.only else coverage_gaps(clump2d, runs)
    nfiles = sum(len(results[n]["files"]) for n in compared)
    if a.action == "regenerate":
        for line in lines:
            print("CHANGED " + line)
        for line in gaps:
            print("WARNING " + line)
        write_reference(manifest, runs, results, compared)
        print("refset: regenerated %d runs, %d files (%d files changed against the old reference, listed above), %.1f s"
              % (len(compared), nfiles, ndiff, seconds))
        print("refset: commit tests/reference/ with the reason for the change in the commit message")
        return 0
    for line in lines + gaps:
        print("DIFF " + line)
    ndiff += len(gaps)
    gone = [n for n in manifest["runs"] if n not in {r["name"] for r in runs}]
    for name in gone:
        print("DIFF %s: in the reference but no longer in runs.toml" % name)
    ndiff += len(gone)
    print("refset: %d runs, %d files, %d differ (%.1f s)" % (len(compared), nfiles, ndiff, seconds))
    if ndiff:
        print("refset: " + REGENERATE_HINT)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
