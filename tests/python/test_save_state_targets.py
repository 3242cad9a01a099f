#!/usr/bin/python3.11
"""Simulation.save_state(path) replaces only a regular file (ctest python_save_state_targets, label
cli): a device node of our own (mknod c 1 3 and c 1 7, in a temporary directory only, never the
machine's /dev), a named pipe, a symbolic link to a file and one to a device node are refused with
clump2d.InputError naming the key 'path' and what the node is, and each node is the same node
afterwards (type, device numbers, inode). A regular file and a new path are written.

    test_save_state_targets.py MODULE_DIR
"""
import os
import stat
import sys
import tempfile

import clump2d  # the module's directory (argv[1]) on PYTHONPATH: tests/scripts.cmake

SCENE = """[scene]
steps = 10
dt = 1e-6
[[grain]]
elements = [[0.0, 0.0, 0.01]]
[[grain]]
elements = [[0.03, 0.0, 0.01]]
[[engine]]
type = "verlet_collider"
[[engine]]
type = "linear_spring"
kn = 1e7
ks = 1e7
mu = 0.5
[[engine]]
type = "leapfrog"
"""


def node_id(path):
    st = os.lstat(path)
    return stat.S_IFMT(st.st_mode), st.st_rdev, st.st_ino


failures = []
with tempfile.TemporaryDirectory(prefix="clump2d_save_state_") as d:
    sim = clump2d.Simulation(SCENE)
    sim.step(5)
    nodes = []
    for name, minor in (("null", 3), ("full", 7)):
        try:
            os.mknod(os.path.join(d, name), 0o666 | stat.S_IFCHR, os.makedev(1, minor))
            nodes.append((name, "is a character device"))
        except PermissionError:
            print(f"save_state_targets: mknod not permitted, {name} skipped")
    os.mkfifo(os.path.join(d, "fifo"))
    nodes.append(("fifo", "is a named pipe"))
    with open(os.path.join(d, "users_file"), "w") as f:
        f.write("the user's own file\n")
    os.symlink(os.path.join(d, "users_file"), os.path.join(d, "link_to_file"))
    nodes.append(("link_to_file", "is a symbolic link"))
    if os.path.exists(os.path.join(d, "null")):
        os.symlink(os.path.join(d, "null"), os.path.join(d, "link_to_device"))
        nodes.append(("link_to_device", "is a symbolic link"))
    os.mkdir(os.path.join(d, "dir"))
    nodes.append(("dir", "is a directory"))
    for name, reason in nodes:
        path = os.path.join(d, name)
        before = node_id(path)
        try:
            sim.save_state(path)
            failures.append(f"{name}: written")
        except clump2d.InputError as e:
            if e.key != "path" or reason not in str(e):
                failures.append(f"{name}: wrong error: key {e.key!r}: {e}")
        except Exception as e:  # noqa: BLE001 (any other error is a failure of this test, reported)
            failures.append(f"{name}: {type(e).__name__} instead of InputError: {e}")
        if node_id(path) != before:
            failures.append(f"{name}: the node was replaced")
    with open(os.path.join(d, "users_file")) as f:
        if f.read() != "the user's own file\n":
            failures.append("the linked file changed")
    # The positive control: a new path and a regular file are written (and read back).
    for name in ("new.state", "users_file"):
        sim.save_state(os.path.join(d, name))
        clump2d.Simulation(SCENE, state=os.path.join(d, name))
    if [n for n in os.listdir(d) if ".tmp." in n]:
        failures.append("a temporary file was left")

for f in failures:
    print("FAIL", f)
print("save_state_targets: ok" if not failures else f"save_state_targets: {len(failures)} failures")
sys.exit(1 if failures else 0)
