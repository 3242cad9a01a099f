// The rows of series.csv as the runner records them: one observation per row, written to the
// partial series and kept at full precision for the shear results (SeriesRow).
//
// A row taken after a step carries the forces that step computed. A run started from a saved
// state (--from) has none yet at its first row: forces are not part of a state, they are computed
// in the step, so the state's own row would read zero stress, zero unbalanced force and zero
// overlap, and a comparison against another engine's first row (which computes them) would measure
// that zero. hold_first_row() keeps that row back; complete_first_row(), after the first step,
// writes it with the stress, unbalanced force and largest overlap of the forces that step computed
// at the loaded configuration. Only the row is composed: the steps are the ones the run makes
// anyway, so the run continues exactly as it would have.
#pragma once

#include <optional>
#include <vector>

#include "run/run_outputs.hpp"

namespace clump2d {

class SeriesRecorder {
 public:
  SeriesRecorder(SeriesFile& file, std::vector<SeriesRow>& rows) : file_(file), rows_(rows) {}

  // The row of the scene as it is now.
  void record(const Scene& s);
  // The row of a loaded state, written by complete_first_row() after the first step.
  void hold_first_row(const Scene& s);
  // After a step: writes the held row (if any) with that step's force measures. Call before the
  // step's own row.
  void complete_first_row(const Scene& s);
  // No step was made: writes the held row (if any) as it was taken.
  void release_first_row();

 private:
  void write(const SeriesRowValues& v);
  SeriesFile& file_;
  std::vector<SeriesRow>& rows_;
  std::vector<long long> scratch_;
  std::optional<SeriesRowValues> held_;
};

}  // namespace clump2d
