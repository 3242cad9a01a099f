#!/usr/bin/env python3
"""ctest check_layers: cmake/check_layers.py passes on the tree and fails on a planted violation.

Usage: check_layers_test.py SOURCE_DIR

The layer folders of the real tree are copied into a temporary directory (the check must see real
files to resolve includes), one wrong-direction include is planted at a time, and the script must
exit 1 naming the file, the line and both layers. Without a plant the copy and the real tree pass.
"""
import os
import shutil
import subprocess
import sys
import tempfile

LAYER_DIRS = ["standalone", "plugin", "bench", "python"]


def run_check(script, root):
    p = subprocess.run([sys.executable, script, root], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def plant(root, rel, line):
    path = os.path.join(root, rel)
    with open(path, encoding="utf-8") as f:
        n = sum(1 for _ in f) + 1  # the planted line is appended, so its number is known
    with open(path, "a", encoding="utf-8") as f:
        f.write(line + "\n")
    return n


def main(argv):
    src = os.path.abspath(argv[1])
    script = os.path.join(src, "cmake", "check_layers.py")
    failures = []

    rc, out = run_check(script, src)
    if rc != 0:
        failures.append(f"the real tree fails the check (rc {rc}):\n{out}")

    # (file that gets the include, include line, its layer, the included layer)
    plants = [
        ("standalone/core/scene.cpp", '#include "protocols/biaxial_protocol.hpp"', "core", "protocols"),
        ("plugin/gravity.cpp", '#include "run/runner.hpp"', "effects", "run"),
        ("python/python_module.cpp", '#include "cli/cli_errors.hpp"', "python", "cli"),
        # The diamond: shapes, effects and protocols are side by side on core, not a chain.
        ("plugin/gravity.cpp", '#include "shapes/assembly.hpp"', "effects", "shapes"),
        ("standalone/protocols/biaxial_measure.cpp", '#include "plugin/contact_law.hpp"', "protocols", "effects"),
        ("standalone/protocols/biaxial_measure.cpp", '#include "shapes/assembly.hpp"', "protocols", "shapes"),
        ("standalone/shapes/assembly.cpp", '#include "protocols/biaxial_measure.hpp"', "shapes", "protocols"),
    ]
    for rel, line, layer, target in plants:
        with tempfile.TemporaryDirectory() as tmp:
            for d in LAYER_DIRS:
                shutil.copytree(os.path.join(src, d), os.path.join(tmp, d))
            rc, out = run_check(script, tmp)
            if rc != 0:
                failures.append(f"the unplanted copy fails (rc {rc}):\n{out}")
                continue
            n = plant(tmp, rel, line)
            rc, out = run_check(script, tmp)
            want = f"{rel}:{n}: layer {layer} includes"
            if rc != 1 or want not in out or f"of layer {target}," not in out:
                failures.append(f"planted {line!r} in {rel}: rc {rc}, expected 1 and {want!r} ... {target}:\n{out}")
            else:
                print(f"caught: {out.splitlines()[0]}")

    for f in failures:
        print("FAIL:", f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
