// The shear results' peak (run/result_schema.cpp): the peak of the curve against the peak of one
// sample. A smooth curve's smoothed peak is its peak (to the curvature over the 0.5 % window); one
// sample 10 deg above a smooth curve is a spike, and the run is not a result.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "run/result_schema.hpp"

using namespace clump2d;

namespace {

// sin(phi) rising to 0.55 at eps_a 0.03 and softening to 0.45, sampled every 1e-4 of strain.
std::vector<SeriesRow> smooth_curve() {
  std::vector<SeriesRow> rows;
  for (int i = 0; i <= 2000; ++i) {
    const double e = 1e-4 * i;
    const double s = e < 0.03 ? 0.55 * std::sin(0.5 * M_PI * e / 0.03) : 0.45 + 0.10 * std::exp(-(e - 0.03) / 0.02);
    rows.push_back({i, e, 0.1 * e, s, "shear"});
  }
  return rows;
}

double deg(double sin_phi) { return std::asin(sin_phi) * 180.0 / M_PI; }

}  // namespace

TEST(ResultSchema, TheSmoothedPeakOfASmoothCurveIsItsPeak) {
  const auto m = shear_metrics(smooth_curve());
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->phi_max_deg, deg(0.55), 1e-9);
  // The window's mean sits below this sharp top (the softening starts at a slope of -5 in sin(phi)
  // per unit strain; the left half of the window is flat) by about an eighth of the window times
  // that slope: 0.003 in sin(phi), 0.22 deg.
  EXPECT_LT(m->phi_max_deg - m->phi_max_smoothed_deg, 0.3);
  EXPECT_GE(m->phi_max_deg, m->phi_max_smoothed_deg);
  EXPECT_TRUE(peak_spike_reason(*m).empty());
}

TEST(ResultSchema, OneSampleTenDegreesAboveTheCurveIsASpikeAndNotAResult) {
  auto rows = smooth_curve();
  rows[1500].sin_phi = std::sin((deg(rows[1500].sin_phi) + 10.0) * M_PI / 180.0);  // eps_a 0.15
  const auto m = shear_metrics(rows);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->eps_a_at_peak, 0.15, 1e-12);
  EXPECT_NEAR(m->phi_max_smoothed_deg, deg(0.55), 0.3);  // the curve's own peak, at 3 %
  const std::string why = peak_spike_reason(*m);
  EXPECT_NE(why.find("the peak is a spike"), std::string::npos) << why;
  // Below the tolerance it stays a result: 2 deg above the curve at the same place.
  rows = smooth_curve();
  rows[300].sin_phi = std::sin((deg(0.55) + 2.0) * M_PI / 180.0);  // at the curve's peak
  const auto m2 = shear_metrics(rows);
  ASSERT_TRUE(m2);
  EXPECT_LT(m2->phi_max_deg - m2->phi_max_smoothed_deg, kSpikeTolerance);
  EXPECT_TRUE(peak_spike_reason(*m2).empty());
}
