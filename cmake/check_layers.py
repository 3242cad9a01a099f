#!/usr/bin/env python3
"""Fails when a file of one layer includes a file of a higher layer (issue 17).

Usage: check_layers.py SOURCE_DIR

Each layer is a static library linking only the layers below it (CMakeLists.txt), but a header
needs no linking: an include in the wrong direction would compile and only show up as a missing
symbol much later, or never, if the function is inline. So the build runs this first (target
check_layers, ALL) and stops on a wrong-direction include, naming the file, the line and both layers.

An include is resolved the way the compiler resolves a quoted one: next to the including file, then
in the include roots (standalone/ and the source root). Its layer is the layer of the folder it was
found in; one that is not found (generated, third party) is ignored unless its first path component
names a layer folder (a misspelt or planted include still counts). Angle-bracket includes are
system or third-party and are not read.
"""
import os
import re
import sys

# Folder (relative to the source root) -> layer.
LAYER_DIRS = {
    "standalone/geometry": "geometry",
    "standalone/core": "core",
    "standalone/shapes": "shapes",
    "plugin": "effects",
    "standalone/protocols": "protocols",
    "standalone/run": "run",
    "bench": "bench",
    "standalone/cli": "cli",
    "python": "python",
}
# Layer -> the layers directly below it; a layer may include itself and everything reachable.
# A diamond, not a chain: shapes (grain outlines, assemblies), effects (laws, colliders, dashpots)
# and protocols (biaxial stages) each build on core alone and know nothing of each other, so an
# effect including a shape, or a protocol including an effect, fails; run is the first layer that
# puts them together (the scene reader builds shapes' assemblies and effects' engines for a
# protocol). cli, python and bench are the top (three users of run); cli also uses bench's
# prepared states (`clump2d bench`), while python and bench include neither cli nor each other.
BELOW = {
    "geometry": [],
    "core": ["geometry"],
    "shapes": ["core"],
    "effects": ["core"],
    "protocols": ["core"],
    "run": ["shapes", "effects", "protocols"],
    "bench": ["run"],
    "cli": ["bench"],
    "python": ["run"],
}
INCLUDE_ROOTS = ["standalone", "."]
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')


def allowed(layer):
    seen, todo = set(), [layer]
    while todo:
        cur = todo.pop()
        if cur not in seen:
            seen.add(cur)
            todo.extend(BELOW[cur])
    return seen


def layer_of(root, path):
    """Layer of a file (absolute path), or None if it is outside every layer folder."""
    rel = os.path.relpath(path, root).replace(os.sep, "/")
    best = None
    for folder, layer in LAYER_DIRS.items():
        if rel.startswith(folder + "/") and (best is None or len(folder) > len(best[0])):
            best = (folder, layer)
    return best[1] if best else None


def include_layer(root, including, name):
    for base in [os.path.dirname(including)] + [os.path.join(root, r) for r in INCLUDE_ROOTS]:
        candidate = os.path.normpath(os.path.join(base, name))
        if os.path.isfile(candidate):
            return layer_of(root, candidate)
    first = name.split("/")[0]
    for folder, layer in LAYER_DIRS.items():
        if first == folder.split("/")[-1]:
            return layer
    return None


def check(root):
    root = os.path.abspath(root)
    violations, files = [], 0
    for folder, layer in sorted(LAYER_DIRS.items()):
        top = os.path.join(root, folder)
        ok = allowed(layer)
        for dirpath, _, names in sorted(os.walk(top)):
            for fname in sorted(names):
                if not fname.endswith((".hpp", ".cpp")):
                    continue
                path = os.path.join(dirpath, fname)
                if layer_of(root, path) != layer:  # a nested layer folder is checked as its own layer
                    continue
                files += 1
                with open(path, encoding="utf-8", errors="replace") as f:
                    for lineno, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        target = include_layer(root, path, m.group(1))
                        if target is not None and target not in ok:
                            rel = os.path.relpath(path, root).replace(os.sep, "/")
                            violations.append(f'{rel}:{lineno}: layer {layer} includes "{m.group(1)}" of layer '
                                              f'{target}, which is not below {layer} (allowed: '
                                              f'{", ".join(sorted(ok))})')
    return violations, files


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    violations, files = check(argv[1])
    for v in violations:
        print(v, file=sys.stderr)
    if violations:
        print(f"check_layers: {len(violations)} wrong-direction include(s); the order is geometry < core < "
              "{shapes | effects | protocols} < run < bench < cli, run < python (README.md, Layout)",
              file=sys.stderr)
        return 1
    if files == 0:
        print(f"check_layers: no source files under {argv[1]}", file=sys.stderr)
        return 2
    print(f"check_layers: {files} files, every include points to the same or a lower layer")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
