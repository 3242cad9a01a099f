#!/usr/bin/env bash
# A short run of the mixture case (cases/biaxial/mixture.toml) and of the same scene loading the
# assembly that run saved (`[assembly] file =`): both must write byte-identical series and
# assembly files. 3000 steps end inside compaction, so both exit 4 (the protocol did not finish,
# the run is marked invalid) with every output written. Usage: mixture_run_check.sh CLUMP2D WORKDIR
set -euo pipefail
bin=$1
work=$2
src=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$work"
mkdir -p "$work"
sed 's/^steps = .*/steps = 3000/' "$src/cases/biaxial/mixture.toml" > "$work/mixture.toml"
# The same scene with the [assembly] table (and its [[assembly.shape]] entries) replaced by `file =`.
awk -v f="$work/first/assembly.csv" '
  /^\[assembly\]/ { print "[assembly]"; print "file = \"" f "\""; skip = 1; next }
  /^\[\[assembly\.shape\]\]/ { skip = 1; next }
  /^\[/ { skip = 0 }
  !skip { print }' "$work/mixture.toml" > "$work/reload.toml"
run() {
  set +e
  "$bin" run "$1" --out "$2" --quiet
  local rc=$?
  set -e
  if [ "$rc" -ne 4 ]; then echo "FAIL: $1 exited $rc, want 4 (stopped inside compaction)"; exit 1; fi
}
run "$work/mixture.toml" "$work/first"
grep -q ' series=mixture ' "$work/first/assembly.csv" || { echo "FAIL: assembly.csv is not a mixture"; exit 1; }
for entry in '# shape 0 name=flake outline=cases/outlines/flake.csv units=mm' \
             '# shape 1 name=g07_high outline=cases/shapes/g07_high.csv units=mm' '# shape 2 name=disc disc=true'; do
  grep -qF "$entry" "$work/first/assembly.csv" || { echo "FAIL: no '$entry' line"; exit 1; }
done
head -2 "$work/first/assembly.types.csv" | grep -q ',decomposition,descriptor_tolerance,units,d_eq_m$' ||
  { echo "FAIL: types file is not v2"; exit 1; }
test "$(wc -l < "$work/first/series.csv")" -ge 6 || { echo "FAIL: too few series rows"; exit 1; }
run "$work/reload.toml" "$work/second"
for f in series.csv assembly.csv assembly.types.csv; do
  cmp "$work/first/$f" "$work/second/$f" || { echo "FAIL: $f differs after reloading the saved mixture"; exit 1; }
done
echo "PASS: mixture run, saved assembly reloaded byte for byte ($(($(grep -vc "^#" "$work/first/assembly.csv") - 1)) grains)"
