#!/usr/bin/env bash
# The progress display of `clump2d run` (issue 18, part 4; ctest cli_progress): on the periodic
# biaxial stability case with plain lines (--no-bar), every stage change is printed with the
# reason the stage ended, and the progress lines give the stage's measure against its target
# (eps_a of shear_strain in shear) with the fraction of that target, not of the step cap (the
# scene's cap is 20,000,000 steps: the shear ends near 0.5 % of it).
#   check_progress.sh CLUMP2D SOURCE_DIR SCRATCH_DIR
set -u
bin=$1 src=$2 out=$3
rm -rf "$out"
log=$("$bin" run "$src/cases/tests/stability/sigma0_4MPa.toml" --out "$out" --no-bar 2>&1)
code=$?
echo "$log"
fail() { echo "cli_progress: FAILED: $1"; exit 1; }
[ $code -eq 0 ] || fail "run exited $code"
changes=$(echo "$log" | grep -cE '^clump2d: stage [a-z]+ ended: .+; stage [a-z]+ begins at step [0-9]+$')
[ "$changes" -eq 3 ] || fail "$changes stage-change lines, expected 3 (compact, equilibrate, consolidate)"
echo "$log" | grep -qE '^clump2d: stage consolidate ended: sigma0 reached within tolerance; stage shear begins' ||
  fail "no line for the start of shear with its reason"
for tenth in 50 90; do
  echo "$log" | grep -qE "^step [0-9]+, stage shear: eps_a 0\.[0-9]+ of 0\.1 \(${tenth}%\), elapsed [0-9.]+ s, stage ETA [0-9]+ s$" ||
    fail "no shear line at ${tenth}% of the target strain with a stage ETA"
done
echo "$log" | grep -qE 'step [0-9]+/20000000' && fail "a line still counts against the step cap"
echo "cli_progress: ok"
