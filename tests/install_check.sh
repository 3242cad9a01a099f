#!/bin/bash
# ctest install_relocatable (label install): `cmake --install` gives a clump2d that needs nothing
# of the tree it was built from.
#   1. install the build into a temporary prefix;
#   2. no installed file names the source or the build directory (`strings` of the binary and of
#      the Python module, grep of every other file): no path compiled in;
#   3. move the prefix elsewhere (relocatable), and make the source and build trees unreachable:
#      hidden under an empty tmpfs in a private mount namespace (unshare -m, root) — or, where
#      mount namespaces are not allowed (an unprivileged container), copy the sources, build and
#      install the copy, and delete the copy, as the issue describes (slower: a full build);
#   4. the installed binary: --version (names the commit and the data directory it found: the
#      moved prefix's share/clump2d), help, a dry run of a bundled biaxial case (its shapes come
#      from share/clump2d/cases/shapes), a bundled run, plot and compare (their Python scripts come
#      from share/clump2d/validation); the installed Python module imported by /usr/bin/python3.11,
#      reading the same case and running a scene.
#   install_check.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
PY=/usr/bin/python3.11
fail() { echo "install_check: FAIL: $*" >&2; exit 1; }

if [ "${1:-}" = "--checks" ]; then
  # Step 4, run with the trees out of reach: PREFIX WORK
  P=$2
  W=$3
  cd "$W"
  bin="$P/bin/clump2d"
  data="$P/share/clump2d"
  # A clean environment: nothing (CLUMP2D_DATA_DIR, PYTHONPATH) may point back at a tree.
  run() { env -i PATH=/usr/bin:/bin HOME="$W" LANG=C.UTF-8 "$@"; }
  out=$(run "$bin" --version) || fail "--version exits non-zero"
  echo "$out"
  echo "$out" | grep -Eq "^clump2d [0-9]+\.[0-9]+\.[0-9]+ \(commit [^)]+\)$" || fail "--version: '$out'"
  echo "$out" | grep -qxF "data: $data" || fail "--version does not find the data in $data: '$out'"
  run "$bin" help | grep -q "biaxial_protocol" || fail "help lists no biaxial_protocol"
  run "$bin" run "$data/cases/biaxial/default.toml" --dry-run > "$W/dry.log" 2>&1 ||
    { cat "$W/dry.log"; fail "dry run of the bundled default case (shapes from $data/cases/shapes)"; }
  grep -q "pipeline:" "$W/dry.log" || fail "dry run printed no pipeline"
  run "$bin" run "$data/cases/tests/clumps_box.toml" --out "$W/run" --quiet || fail "bundled run failed"
  [ -s "$W/run/summary.json" ] || fail "bundled run wrote no summary.json"
  # Two synthetic biaxial runs for plot and compare (their scripts are installed files).
  "$PY" - "$W" <<'PYEOF'
import json, math, os, sys
w = sys.argv[1]
for name, s3 in (("a", 1e6), ("b", 1e6)):
    d = os.path.join(w, name)
    os.makedirs(d)
    with open(os.path.join(d, "series.csv"), "w") as f:
        f.write("step,time,stage,eps_xx,eps_yy,eps_a,eps_v,sxx,syy,sxy,p,q,sin_phi\n")
        for i in range(60):
            x = 0.001 * i
            s = 0.5 * (1 - math.exp(-x / 0.01)) + (0.01 if name == "b" else 0)
            s1 = s3 * (1 + s) / (1 - s)
            f.write(f"{i},0,shear,0,0,{x},{0.2 * x},{s3},{s1},0,{(s1 + s3) / 2},{(s1 - s3) / 2},{s}\n")
    json.dump({"scene": name, "version": "0.1.0", "sigma0_Pa": s3, "boundary": "periodic",
               "grain_types": ["g01_high_f0.02_d12mm"]}, open(os.path.join(d, "summary.json"), "w"))
PYEOF
  run "$bin" plot "$W/a" > "$W/plot.log" 2>&1 || { cat "$W/plot.log"; fail "clump2d plot (validation/plot_run.py from $data)"; }
  [ -s "$W/a/pq.svg" ] && [ -s "$W/a/sin_phi.png" ] || fail "clump2d plot wrote no figures"
  run "$bin" compare "$W/a" "$W/b" --out "$W/cmp" > "$W/cmp.log" 2>&1 || { cat "$W/cmp.log"; fail "clump2d compare"; }
  [ -s "$W/cmp/sin_phi.png" ] || { cat "$W/cmp.log"; fail "clump2d compare drew no plot (validation/plot_compare.py from $data)"; }
  site=$(ls -d "$P"/lib/python3*/*-packages | head -1)
  run PYTHONPATH="$site" "$PY" - "$P" "$data" "$W" <<'PYEOF' || fail "the installed Python module"
import os, sys
prefix, data, w = sys.argv[1:]
import clump2d
assert clump2d.__file__.startswith(prefix), clump2d.__file__
sc = clump2d.read_scene(os.path.join(data, "cases/biaxial/default.toml"))  # shapes from the data dir
assert len(sc["grains"]["mass"]) > 100, len(sc["grains"]["mass"])
clump2d.run_to_dir(os.path.join(data, "cases/tests/clumps_box.toml"), os.path.join(w, "py_run"))
assert os.path.getsize(os.path.join(w, "py_run", "summary.json")) > 0
print(f"install_check: module {clump2d.__version__} at {clump2d.__file__}: {len(sc['grains']['mass'])} grains read")
PYEOF
  echo "install_check: installed binary and module work from $P"
  exit 0
fi

BUILD=$(readlink -f "$1")
SRC=$(readlink -f "$2")
W=$(mktemp -d /tmp/clump2d_install.XXXXXX)
trap 'rm -rf "$W"' EXIT
SELF=$(readlink -f "$0")
cp "$SELF" "$W/install_check.sh"  # the copy runs the checks: this file may be in a hidden tree

mode=hide
unshare --mount --propagation private true 2> /dev/null || mode=copy
[ "${CLUMP2D_INSTALL_CHECK_MODE:-}" = copy ] && mode=copy  # to try the fallback where unshare works
if [ $mode = copy ]; then
  echo "install_check: copy mode (no mount namespace, or CLUMP2D_INSTALL_CHECK_MODE=copy): building and installing a copy of the sources"
  mkdir "$W/src"
  tar -C "$SRC" --exclude='./build*' --exclude=./.git --exclude=./runs --exclude=./.snakemake -cf - . | tar -C "$W/src" -xf -
  cmake -S "$W/src" -B "$W/build" -DCMAKE_BUILD_TYPE=Release -DCLUMP2D_BUILD_TESTS=OFF -DCLUMP2D_BUILD_BENCH=OFF \
    > "$W/configure.log" 2>&1 || { tail -20 "$W/configure.log"; fail "configure the copy"; }
  # (CLUMP2D_BUILD_JOBS: fewer jobs on a shared machine.)
  cmake --build "$W/build" -j"${CLUMP2D_BUILD_JOBS:-$(nproc)}" --target clump2d clump2d_py > "$W/build.log" 2>&1 ||
    { tail -20 "$W/build.log"; fail "build the copy"; }
  SRC="$W/src"
  BUILD="$W/build"
fi

cmake --install "$BUILD" --prefix "$W/prefix" > "$W/install.log" 2>&1 || { cat "$W/install.log"; fail "cmake --install"; }
[ -x "$W/prefix/bin/clump2d" ] || fail "no bin/clump2d installed"
ls "$W"/prefix/lib/python3*/*-packages/clump2d*.so > /dev/null 2>&1 || fail "no Python module installed"
for f in validation/plot_run.py validation/plot_compare.py validation/campaign/report.py validation/campaign/Snakefile \
         cases/biaxial/default.toml cases/shapes; do
  [ -e "$W/prefix/share/clump2d/$f" ] || fail "share/clump2d/$f not installed"
done
[ -f "$W/prefix/share/doc/clump2d/LICENSE" ] && [ -f "$W/prefix/share/doc/clump2d/CITATION.cff" ] || fail "LICENSE / CITATION.cff not installed"
for f in README.md docs/exit-codes.md docs/scene-format.md docs/python.md docs/image.md; do
  [ -f "$W/prefix/share/doc/clump2d/$f" ] || fail "share/doc/clump2d/$f not installed (the README's links)"
done
[ -f "$W/prefix/share/clump2d/validation/image/trace_grains.py" ] || fail "validation/image/trace_grains.py not installed"

# No path of the source or build tree in any installed file (binaries through strings).
for f in "$W/prefix/bin/clump2d" "$W"/prefix/lib/python3*/*-packages/clump2d*.so; do
  for tree in "$SRC" "$BUILD"; do
    if strings "$f" | grep -qF "$tree"; then
      strings "$f" | grep -F "$tree" | head -3
      fail "$f has the path $tree compiled in"
    fi
  done
done
if grep -rlIF -e "$SRC" -e "$BUILD" "$W/prefix" | grep -q .; then
  grep -rlIF -e "$SRC" -e "$BUILD" "$W/prefix" | head -5
  fail "installed text files name the source or build tree"
fi

mkdir "$W/moved"
mv "$W/prefix" "$W/moved/clump2d-prefix"
P="$W/moved/clump2d-prefix"
if [ $mode = copy ]; then
  rm -rf "$W/src" "$W/build"
  bash "$W/install_check.sh" --checks "$P" "$W"
else
  # Empty tmpfs over the source tree (and the build tree, when it is elsewhere): for the checks,
  # the trees are gone; for every other process on the machine nothing changes.
  hide="mount -t tmpfs none '$SRC'"
  case "$BUILD/" in "$SRC"/*) ;; *) hide="$hide && mount -t tmpfs none '$BUILD'" ;; esac
  unshare --mount --propagation private bash -c "$hide && [ -z \"\$(ls -A '$SRC')\" ] && bash '$W/install_check.sh' --checks '$P' '$W'"
fi
echo "install_check: PASS ($mode)"
