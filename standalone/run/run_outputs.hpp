// What a run writes into its output directory, and how: the series rows (columns, units, the
// partial file they accumulate in, checked at every write), the rows a checkpoint carries, the
// files an earlier run may have left there, and the exit codes (docs/exit-codes.md).
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "protocols/observables.hpp"
#include "core/scene.hpp"
#include "run/result_schema.hpp"  // SeriesRow
#include "run/series_columns.hpp"  // the columns and SeriesRowValues

namespace clump2d {


// The process exit codes of `clump2d run` (one table: docs/exit-codes.md).
enum ExitCode : int {
  kExitOk = 0,            // finished; the result is valid
  kExitInternal = 1,      // an unexpected error (a bug: please report it)
  kExitInput = 2,         // the scene, a state or the command line is wrong; nothing written
  kExitBlowUp = 3,        // numerical blow-up, tunnelling or a crush: summary.json "valid": false, no results
  kExitInvalid = 4,       // finished, but a stage did not end on its criterion: "valid": false with the reasons
  kExitOutput = 5,        // a result file could not be written (disk full, size limit): nothing looks complete
  kExitInterrupt = 130,   // SIGINT: checkpoint written, continue with --resume
  kExitTerminate = 143,   // SIGTERM: the same
};

// The row values at the scene's clock (SeriesRowValues and format_series_row: run/series_columns.hpp).
SeriesRowValues series_row_values(const Scene& s, const Observation& o, double energy_error);
std::string format_series_row(const Scene& s, const Observation& o, double energy_error);

// What the processes of a run spent up to its last checkpoint (a resumed run adds its own, so
// timing.json gives the whole run's cost): CPU s of all threads, wall s, processes.
struct RunCost {
  double cpu_s = 0.0;
  double wall_s = 0.0;
  long long processes = 0;
};

// The runner's section of a checkpoint: where the run started (its step cap counts from there),
// the cost so far, its rows so far, then `tail` (the VTK output's grain displacements).
std::string encode_run_section(long long run_start_step, const RunCost& spent, const std::vector<SeriesRow>& rows,
                               const std::string& tail);
void decode_run_section(const std::string& data, const std::string& origin, long long& run_start_step, RunCost& spent,
                        std::vector<SeriesRow>& rows, std::string& tail);

// The partial series a resumed run continues: its header and exactly the checkpoint's rows (the
// steps must match one for one; rows after the checkpoint step are dropped). Throws InputError
// (exit 2) when the file is missing or does not match, instead of dropping rows silently.
std::string kept_series_text(const std::filesystem::path& partial, const std::vector<SeriesRow>& rows, long long step);

// Writes series rows to the partial file; every write and flush is checked (OutputError).
class SeriesFile {
 public:
  void open(const std::filesystem::path& path, const std::string& initial_text);
  void write(const std::string& text);
  void flush();
  void close();

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

// Refuses (InputError naming --out, exit 2) an output directory where a name the run writes
// (series.csv, summary.json, checkpoint.state, snapshots, vtk_*.pvd, vtk/ and its frames, ...)
// exists and is not a regular file: a device, pipe, socket, directory or symbolic link is never
// replaced (core/output_target.hpp). Called before a run or a resume touches the directory.
void check_run_outputs_replaceable(const std::filesystem::path& dir);

// Removes what an earlier run left in `dir` (results, snapshots, states, checkpoint, partial and
// temporary files) so that a failed run cannot leave an old result looking current. Other files
// are kept.
void clear_run_outputs(const std::filesystem::path& dir);
// Removes temporary files of interrupted atomic writes ("<name>.tmp.<pid>").
void remove_temporary_files(const std::filesystem::path& dir);

}  // namespace clump2d
