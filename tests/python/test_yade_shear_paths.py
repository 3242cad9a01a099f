#!/usr/bin/python3.11
"""The YADE mapping of biaxial_protocol's shear paths (validation/yade/shear_paths.py):
  - setup_text writes the engine setup of each path as YADE Python that compiles: constant_volume a
    PyRunner that sets O.cell.velGrad (no PeriTriaxController), cyclic a PeriTriaxController with the
    lateral stress at -sigma0 (stressMask = 1) and the axial rate shear_rate; an unknown path refuses;
  - with yade on the PATH, both paths run through run_case.py (`yade -x`) from a consolidated native
    state of 40 grains (~5 s each): the file yade_shear_path.py of the run is that text, the constant
    volume run holds det(hSize) to 1e-12, the cyclic run reverses at +-amplitude and ends at 0.

    test_yade_shear_paths.py CLUMP2D_BINARY SCRATCH_DIR
"""
import json
import shutil
import subprocess
import sys
from pathlib import Path

from validation.yade import shear_paths  # PYTHONPATH = the repository (ctest's CLUMP2D_VALIDATION_ENV)

REPO = Path(__file__).resolve().parents[2]

clump2d, scratch = sys.argv[1], Path(sys.argv[2])
shutil.rmtree(scratch, ignore_errors=True)
scratch.mkdir(parents=True)
failures = []


def check(name, ok, detail=""):
    print("%-60s %s %s" % (name, "ok" if ok else "FAILED", detail))
    if not ok:
        failures.append(name)


prm = {"sigma0": 1e6, "shear_rate": 0.5, "servo_max_rate": 20.0, "shear_strain": 0.02}
cv = shear_paths.setup_text(dict(prm, shear_path="constant_volume"))
compile(cv, "<constant_volume>", "exec")
check("constant_volume: a PyRunner, no PeriTriaxController", "PyRunner(" in cv and "PeriTriaxController" not in cv)
check("constant_volume: the axial rate in velGrad", "-0.5" in cv and "velGrad" in cv, cv)
cy = shear_paths.setup_text(dict(prm, shear_path="cyclic", cyclic_amplitude=0.004, cyclic_cycles=2))
compile(cy, "<cyclic>", "exec")
check("cyclic: PeriTriaxController, x stress-controlled", "PeriTriaxController(" in cy and "stressMask=1" in cy)
check("cyclic: goal x = -sigma0, rates (servo_max_rate, shear_rate)",
      "goal=Vector3(-1000000.0, -1.0, 0.0)" in cy and "maxStrainRate=Vector3(20.0, 0.5, 0.0)" in cy, cy)
try:
    shear_paths.setup_text(dict(prm, shear_path="undrained"))
    check("an unknown path refuses", False)
except SystemExit as e:
    check("an unknown path refuses", "no YADE mapping" in str(e), str(e))

if shutil.which("yade") is None:
    print("test_yade_shear_paths: yade not found, the runs are skipped")
else:
    # A consolidated native state, then the shear-only scene without contact_dashpot (not mapped).
    scene = (REPO / "tests/reference/scenes/biaxial_periodic.toml").read_text()
    prep = scene.replace('type = "biaxial_protocol"\n', 'type = "biaxial_protocol"\nend_stage = "consolidate"\n')
    (scratch / "prep.toml").write_text(prep)
    r = subprocess.run([clump2d, "run", str(scratch / "prep.toml"), "--out", str(scratch / "prep"), "--quiet"],
                       capture_output=True, text=True)
    state = scratch / "prep" / "state_2_consolidate.state"
    check("native prep to consolidate", r.returncode == 0 and state.exists(), r.stderr[-300:])
    lines, skip = [], False
    for line in scene.splitlines():
        if line == "[[engine]]":
            skip = False
        if line == 'type = "contact_dashpot"':
            skip = True
            lines.pop()
        if not skip and not line.startswith(("shear_strain", "start_stage")):
            lines.append(line)
    base = "\n".join(lines) + "\n"
    for path, keys in (("constant_volume", 'shear_strain = 0.01\n'),
                       ("cyclic", 'cyclic_amplitude = 0.003\ncyclic_cycles = 1\n')):
        text = base.replace('type = "biaxial_protocol"\n', 'type = "biaxial_protocol"\nstart_stage = "shear"\n'
                            'shear_path = "%s"\n%s' % (path, keys))
        (scratch / (path + ".toml")).write_text(text)
        out = scratch / ("yade_" + path)
        r = subprocess.run(["yade", "-n", "-j1", "-x", str(REPO / "validation/yade/run_case.py"),
                            str(scratch / (path + ".toml")), "--state", str(state), "--out", str(out)],
                           capture_output=True, text=True, timeout=300)
        ok = r.returncode == 0 and (out / "summary.json").exists()
        check("yade %s runs" % path, ok, (r.stdout + r.stderr)[-400:])
        if not ok:
            continue
        j = json.loads((out / "summary.json").read_text())
        written = (out / "yade_shear_path.py").read_text() if (out / "yade_shear_path.py").exists() else ""
        check("yade %s: yade_shear_path.py is the setup run" % path, written.startswith("# biaxial_protocol shear_path"))
        if path == "constant_volume":
            dev = j["constant_volume"]["area_max_rel_deviation"]
            check("yade constant_volume: det(hSize) held", dev < 1e-12, "max |A/A0 - 1| = %g" % dev)
        else:
            rev = [p["eps_a"] for p in j["cyclic"]["reversals"]]
            check("yade cyclic: +a, -a, 0", len(rev) == 3 and abs(rev[0] - 0.003) < 1e-4 and abs(rev[1] + 0.003) < 1e-4
                  and abs(rev[2]) < 1e-4, str(rev))

if failures:
    sys.exit("test_yade_shear_paths: %d failed: %s" % (len(failures), ", ".join(failures)))
print("test_yade_shear_paths: ok")
