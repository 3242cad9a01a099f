#!/usr/bin/python3.11
"""The compare command the split route prints is one that runs (validation/split_route.py; ctest
split_route_command, issue 30). On two synthetic run directories:
  - both valid: the printed command has no --allow-invalid, names cross_engine.toml, and exits 0;
  - one marked "valid": false: the command has --allow-invalid, invalid_runs() names the run and its
    reason, and the command exits 0 (without the flag compare refuses it: exit 2);
  - "valid": "false" (a string) counts as invalid, as compare reads it.

    test_split_route.py CLUMP2D_BINARY SCRATCH_DIR
"""
import json
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from validation import split_route  # the repository on PYTHONPATH (tests/scripts.cmake)

REPO = Path(__file__).resolve().parents[2]

clump2d, scratch = sys.argv[1], Path(sys.argv[2])
shutil.rmtree(scratch, ignore_errors=True)
failures = []


def check(name, ok, detail=""):
    print("%-52s %s %s" % (name, "ok" if ok else "FAILED", detail))
    if not ok:
        failures.append(name)


def run_dir(d: Path, summary: dict):
    d.mkdir(parents=True)
    rows = "".join("%d,shear,%.4f,%.5f,%.4f\n" % (i, 0.002 * i, 0.0001 * i, 0.1 + 0.01 * i) for i in range(51))
    (d / "series.csv").write_text("step,stage,eps_a,eps_v,sin_phi\n" + rows)
    (d / "summary.json").write_text(json.dumps(summary))


def printed(out: Path) -> str:
    invalid = split_route.invalid_runs([out / "native", out / "yade"])
    return split_route.commands("yade", ["yade"], Path("scene.toml"), out, clump2d, allow_invalid=bool(invalid))[2]


out = scratch / "valid"
run_dir(out / "native", {"valid": True})
run_dir(out / "yade", {"version": "yade 2023.02a"})  # YADE's summary has no "valid" when it is one
cmd = printed(out)
code = subprocess.run(shlex.split(cmd), capture_output=True, text=True).returncode
check("valid pair: no --allow-invalid", "--allow-invalid" not in cmd, cmd)
check("valid pair: judged by cross_engine.toml", "cross_engine.toml" in cmd, cmd)
check("valid pair: the printed command exits 0", code == 0, "exit %d" % code)

out = scratch / "invalid"
run_dir(out / "native", {"valid": True})
run_dir(out / "yade", {"valid": False, "invalid_reasons": ["the peak is a spike: test"]})
cmd = printed(out)
names = split_route.invalid_runs([out / "native", out / "yade"])
code = subprocess.run(shlex.split(cmd), capture_output=True, text=True).returncode
plain = subprocess.run(shlex.split(cmd.replace(" --allow-invalid", "")), capture_output=True, text=True).returncode
check("invalid run: named with its reason", len(names) == 1 and "the peak is a spike: test" in names[0], str(names))
check("invalid run: the command says --allow-invalid", "--allow-invalid" in cmd, cmd)
check("invalid run: the printed command exits 0", code == 0, "exit %d" % code)
check("invalid run: without the flag compare refuses (exit 2)", plain == 2, "exit %d" % plain)

out = scratch / "string"
run_dir(out / "native", {"valid": True})
run_dir(out / "yade", {"valid": "false"})
check("valid \"false\" (a string) counts as invalid", len(split_route.invalid_runs([out / "native", out / "yade"])) == 1)

print("split_route_command: %s" % ("ok" if not failures else "FAILED: " + ", ".join(failures)))
sys.exit(1 if failures else 0)
