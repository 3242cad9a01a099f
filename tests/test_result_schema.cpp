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

// A curve still rising at its last row peaks there, and the window about that row holds only the
// rows before it: their mean sits below the peak by the slope times a quarter window. The YADE
// shear of the split route (validation/yade/cases/route_four_stage.toml, 0.3 % of axial strain,
// a row every 200 steps) read 3.3 deg below its last row and was refused as a spike while the
// native run of the same curve, sampled 0.03 % later, passed. On the trend of the rows beside it,
// such a peak is the curve's.
TEST(ResultSchema, ACurveRisingIntoItsLastRowIsNotASpike) {
  const std::vector<SeriesRow> yade_split = {{0, 0.0, 0.0, 0.04606323531, "shear"},
                                             {200, 0.0006040381836, 0.0, 0.06240065657, "shear"},
                                             {400, 0.001207866105, 0.0, 0.08435337672, "shear"},
                                             {600, 0.001811694026, 0.0, 0.1151025621, "shear"},
                                             {800, 0.002415521947, 0.0, 0.1450749864, "shear"},
                                             {995, 0.003001235031, 0.0, 0.1736208317, "shear"}};
  const auto m = shear_metrics(yade_split);
  ASSERT_TRUE(m);
  EXPECT_GT(m->phi_max_deg - m->phi_max_smoothed_deg, kSpikeTolerance);  // what the mean alone says
  ASSERT_TRUE(m->phi_peak_trend_deg);
  EXPECT_NEAR(*m->phi_peak_trend_deg, m->phi_max_deg, 0.5);
  EXPECT_TRUE(peak_spike_reason(*m).empty()) << peak_spike_reason(*m);
  // A steep straight rise sampled densely: the trend is the line itself.
  std::vector<SeriesRow> rise;
  for (int i = 0; i <= 100; ++i) rise.push_back({i, 1e-4 * i, 0.0, 0.05 + 60.0 * 1e-4 * i, "shear"});
  const auto r = shear_metrics(rise);
  ASSERT_TRUE(r && r->phi_peak_trend_deg);
  EXPECT_GT(r->phi_max_deg - r->phi_max_smoothed_deg, kSpikeTolerance);
  EXPECT_NEAR(*r->phi_peak_trend_deg, r->phi_max_deg, 1e-9);
  EXPECT_TRUE(peak_spike_reason(*r).empty()) << peak_spike_reason(*r);
  // A peak in the middle has a whole window: no trend.
  const auto mid = shear_metrics(smooth_curve());
  ASSERT_TRUE(mid);
  EXPECT_FALSE(mid->phi_peak_trend_deg);
}

TEST(ResultSchema, OneSampleAboveTheCurveAtTheLastRowIsStillASpike) {
  auto rows = smooth_curve();
  rows.back().sin_phi = std::sin((deg(rows.back().sin_phi) + 10.0) * M_PI / 180.0);  // eps_a 0.2, the last row
  const auto m = shear_metrics(rows);
  ASSERT_TRUE(m && m->phi_peak_trend_deg);
  EXPECT_NEAR(m->eps_a_at_peak, 0.2, 1e-12);
  const std::string why = peak_spike_reason(*m);
  EXPECT_NE(why.find("the peak is a spike"), std::string::npos) << why;
  // The same at the last row of a rising curve: 10 deg above its trend.
  std::vector<SeriesRow> rise;
  for (int i = 0; i <= 100; ++i) rise.push_back({i, 1e-4 * i, 0.0, 0.05 + 20.0 * 1e-4 * i, "shear"});
  rise.back().sin_phi = std::sin((deg(rise.back().sin_phi) + 10.0) * M_PI / 180.0);
  const auto r = shear_metrics(rise);
  ASSERT_TRUE(r);
  EXPECT_NE(peak_spike_reason(*r).find("trend of the sin(phi) rows beside it"), std::string::npos) << peak_spike_reason(*r);
}
