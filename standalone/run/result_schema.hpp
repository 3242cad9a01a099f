// The result schema of a run, in one place: the series.csv columns with their units, and the shear
// results summary.json carries (peak, dilation at 18 %, residual). The native runner writes them
// from here, and the Python module exposes the same functions (clump2d.series_columns(),
// series_units(), shear_metrics()), so the YADE and LIGGGHTS drivers write and compute exactly
// what a native run does instead of keeping their own copies.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace clump2d {

// The series.csv column names, in order (the columns' table: run/series_columns.hpp).
std::vector<std::string> series_column_names();

// One series row as the results are computed from it, at full precision (the text in series.csv
// has 10 significant digits; a resumed run's peak must not be re-read from it).
struct SeriesRow {
  long long step = 0;
  double eps_a = 0.0, eps_v = 0.0, sin_phi = 0.0;
  std::string stage;
};

// What the shear stage gave, from its rows (stage "shear", in order):
//   peak        the row of largest sin(phi) (the first of equal ones);
//   dilation    eps_v at eps_a = dilation_strain, linear between the bracketing rows; none when
//               the shear did not reach it;
//   residual    the mean sin(phi) of the rows within residual_window of the last eps_a, as an angle;
//   smoothed peak  the largest mean sin(phi) over the rows within +-kPeakWindow/2 of a row's eps_a,
//               as an angle: the peak of the curve, not of one sample's noise;
//   peak trend  when the peak's window is cut by an end of the shear rows: the least-squares line
//               through the window's other rows at the peak's eps_a, as an angle (none otherwise).
struct ShearMetrics {
  double sin_phi_max = 0.0, phi_max_deg = 0.0, eps_a_at_peak = 0.0;
  double phi_max_smoothed_deg = 0.0;
  std::optional<double> phi_peak_trend_deg;
  std::optional<double> dilation_at_18;
  double phi_residual_deg = 0.0, eps_a_final = 0.0, eps_v_final = 0.0;
};
constexpr double kDilationStrain = 0.18;  // the paper's Tables 3 and 5 read eps_v at 18 % axial strain
constexpr double kResidualWindow = 0.02;  // - (axial strain)
constexpr double kPeakWindow = 0.005;     // - (axial strain)
// A peak more than this above the smoothed peak is one sample's spike, not the specimen's strength
// (degrees): above the spread of the periodic cells' peaks, below the circular specimen's spikes
// (docs/shape_study.md, "Peaks that are spikes").
constexpr double kSpikeTolerance = 3.0;

// None when there is no shear row.
std::optional<ShearMetrics> shear_metrics(const std::vector<SeriesRow>& rows);

// Why m's peak is not a result (phi_max more than kSpikeTolerance above the smoothed peak and, when
// there is one, above the peak trend), one sentence for summary.json's invalid_reasons; empty when
// it is one. A curve rising into its last row peaks on its trend: not a spike.
std::string peak_spike_reason(const ShearMetrics& m);

// The summary.json keys of m, in summary.json's order (dilation_at_18 null when unreached).
void write_shear_metrics(const ShearMetrics& m, nlohmann::ordered_json& j);

}  // namespace clump2d
