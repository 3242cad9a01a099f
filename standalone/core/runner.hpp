// Runs a loaded scene: sets up the engines, steps until the step limit or a protocol stops it,
// writes series.csv, summary.json, snapshots and checkpoints into the output directory.
// Every result file is written through a temporary name and a rename: a run that dies leaves no
// half-written result (series rows accumulate in .series.csv.partial until the end).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "core/scene_reader.hpp"

namespace clump2d {

struct RunOptions {
  std::filesystem::path out_dir;
  std::optional<std::filesystem::path> from_state;  // start from a saved mechanical state
  bool resume = false;                              // continue from out_dir/checkpoint.state
  int progress = -1;                                // 1 bar, 0 plain lines, -1 auto (bar on a terminal)
  bool quiet = false;
};

struct RunResult {
  int exit_code = 0;     // 0 done, 3 numerical blow-up, 130 interrupted (checkpoint written)
  std::string message;   // one-line summary for the terminal
};

RunResult run_scene(LoadedScene& loaded, const RunOptions& options);

// Sets up the engines and runs `steps` steps with no output (tests, the Python module).
void setup_engines(Scene& scene);
void advance(Scene& scene, long long steps);

}  // namespace clump2d
