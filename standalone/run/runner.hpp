// Runs a loaded scene: sets up the engines, steps until the step limit or a protocol stops it,
// writes series.csv, summary.json, snapshots and checkpoints into the output directory.
// Every result file is written through a temporary name and a rename, and every write is checked:
// a run that dies or fails leaves no half-written or stale result (series rows accumulate in
// .series.csv.partial until the end; a fresh run first removes an earlier run's files). A stage
// that did not end on its criterion makes summary.json "valid": false (exit 4); a numerical
// failure writes no result at all (exit 3).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "run/scene_reader.hpp"

namespace clump2d {

struct RunOptions {
  std::filesystem::path out_dir;
  std::optional<std::filesystem::path> from_state;  // start from a saved mechanical state
  bool resume = false;                              // continue from out_dir/checkpoint.state
  int progress = -1;                                // 1 bar, 0 plain lines, -1 auto (bar on a terminal)
  bool quiet = false;
};

struct RunResult {
  int exit_code = 0;     // ExitCode (run_outputs.hpp; docs/exit-codes.md)
  std::string message;   // one-line summary for the terminal
};

RunResult run_scene(LoadedScene& loaded, const RunOptions& options);

// Sets up the engines and runs `steps` steps with no output (tests, the Python module). An engine's
// setup error is an InputError naming the engine (exit 2). start_ledger: the energy ledger's
// initial value from the current state (false when resuming a checkpoint that holds it).
void setup_engines(Scene& scene, bool start_ledger = true);
// One step: forces reset, every engine in the listed order, the clock advanced. The only step
// loop body: run_scene, advance and advance_checked use it.
void step_once(Scene& scene);
void advance(Scene& scene, long long steps);
// As advance, with the runner's numerical guards after every step (run_guards.hpp): returns ""
// or the reason the state is not sound (the run stops at that step).
std::string advance_checked(Scene& scene, long long steps);

}  // namespace clump2d
