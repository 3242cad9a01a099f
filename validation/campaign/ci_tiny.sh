#!/bin/bash
# CI end to end of the campaign workflow in its tiny configuration (40 grains, 2 % strain):
# cases -> assemblies -> preps -> 25 runs -> comparisons -> report, then checks that
#   * `clump2d report` writes the same report from the results directory;
#   * every run wrote summary.json with phi_max_deg, the report has Tables 2-5 and Figures 7-14
#     (check_tiny.py: 300 dpi PNG + SVG, TINY watermark, legends, the paper's values overlaid);
#   * a second invocation has nothing to do (finished runs are not redone);
#   * a deleted run is the only job redone;
#   * an interrupted run resumes through the workflow from its checkpoint, byte-identical;
#   * the Slurm profile loads and, with everything done, plans no job (no change to the workflow);
#   * cases/paper is what make_cases.py writes.
#   ci_tiny.sh CLUMP2D_BINARY [WORK_DIR]
set -euo pipefail
CLUMP2D=$(readlink -f "$1")
WORK=${2:-$(mktemp -d /tmp/clump2d_campaign_tiny.XXXXXX)}
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
PY=/usr/bin/python3.11
rm -rf "$WORK/results" "$WORK/meta"
mkdir -p "$WORK/meta"
SM=(snakemake -s "$HERE/Snakefile" --directory "$WORK/meta" --config tiny=true results="$WORK/results" clump2d="$CLUMP2D")
fail() { echo "ci_tiny: FAIL: $*" >&2; exit 1; }

"$PY" "$HERE/make_cases.py" --check --out "$ROOT/cases/paper" || fail "cases/paper is out of date (run validation/campaign/make_cases.py)"

start=$(date +%s)
"${SM[@]}" --cores 2 --quiet > "$WORK/run1.log" 2>&1 || { tail -40 "$WORK/run1.log"; fail "workflow failed"; }
echo "ci_tiny: workflow done in $(( $(date +%s) - start )) s"

n=$(ls "$WORK"/results/runs/*/summary.json | grep -vc _prep)
[ "$n" -eq 25 ] || fail "expected 25 case summaries, found $n"
"$PY" "$HERE/check_tiny.py" "$WORK/results" || fail "outputs incomplete"

# The same report through the CLI (`clump2d report`, the issue's command), into another directory.
"$CLUMP2D" report "$WORK/results" --out "$WORK/report_cli" > "$WORK/report_cli.log" 2>&1 || { cat "$WORK/report_cli.log"; fail "clump2d report failed"; }
grep -q "Table 5" "$WORK/report_cli/report.md" || fail "clump2d report wrote no Table 5"
[ -s "$WORK/report_cli/report.html" ] || fail "clump2d report wrote no HTML"

"${SM[@]}" --cores 2 -n > "$WORK/run2.log" 2>&1 || fail "second dry run failed"
grep -q "Nothing to be done" "$WORK/run2.log" || { cat "$WORK/run2.log"; fail "a finished workflow was planned again"; }

# Snakemake does not rebuild a missing intermediate file while the final target is up to date, so
# the report goes too: then exactly the deleted run, its comparison and the report are redone.
rm "$WORK/results/runs/round_p2/summary.json" "$WORK/results/report/report.md"
"${SM[@]}" --cores 2 -n > "$WORK/run3.log" 2>&1 || fail "third dry run failed"
grep -Eq "^run_case +1 " "$WORK/run3.log" || { cat "$WORK/run3.log"; fail "expected exactly one run_case job after deleting one run"; }
grep -Eq "^total +4 " "$WORK/run3.log" || { cat "$WORK/run3.log"; fail "expected 4 jobs (run, compare p2, report, all)"; }
"${SM[@]}" --cores 2 --quiet > "$WORK/run3b.log" 2>&1 || fail "redoing one run failed"
[ -f "$WORK/results/runs/round_p2/summary.json" ] || fail "round_p2 not redone"

# An interrupted run resumes through the workflow, byte-identical to the uninterrupted one (SIGTERM
# half way through round_p2's rows: the job fails with a checkpoint, the next invocation resumes it).
cp "$WORK/results/runs/round_p2/series.csv" "$WORK/round_p2.whole.csv"
mid=$(awk -F, 'NR > 1 { n++; s[n] = $1 } END { print s[int(n / 2)] }' "$WORK/results/runs/round_p2/series.csv")
rm "$WORK/results/runs/round_p2/summary.json" "$WORK/results/report/report.md"
if CLUMP2D_TEST_INTERRUPT="term@$mid" "${SM[@]}" --cores 1 --quiet > "$WORK/run4.log" 2>&1; then fail "round_p2 was not interrupted at step $mid"; fi
[ -f "$WORK/results/runs/round_p2/checkpoint.state" ] || fail "no checkpoint after interrupting round_p2 at step $mid"
"${SM[@]}" --cores 2 --quiet > "$WORK/run4b.log" 2>&1 || { tail -20 "$WORK/run4b.log"; cat "$WORK/results/logs/round_p2.log"; fail "resuming round_p2 through the workflow failed"; }
cmp -s "$WORK/results/runs/round_p2/series.csv" "$WORK/round_p2.whole.csv" || fail "round_p2 resumed through the workflow differs from the uninterrupted run"

(cd "$WORK/meta" && "${SM[@]}" --profile "$HERE/slurm" -n > "$WORK/slurm.log" 2>&1) || { cat "$WORK/slurm.log"; fail "slurm profile dry run"; }
grep -q "Nothing to be done" "$WORK/slurm.log" || { cat "$WORK/slurm.log"; fail "slurm profile plans jobs"; }
echo "ci_tiny: PASS ($(( $(date +%s) - start )) s)"
