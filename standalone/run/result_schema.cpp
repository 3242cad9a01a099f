#include "run/result_schema.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "run/series_columns.hpp"

namespace clump2d {

std::vector<std::string> series_column_names() {
  std::vector<std::string> names;
  for (const SeriesColumn& c : series_columns()) names.emplace_back(c.name);
  return names;
}

namespace {

// The peak's window cut by an end of the shear rows (a curve still rising at its last row, or
// falling from its first): the mean over what is left of the window sits below the peak by the
// slope times a quarter window, which on a steep rise is more than the spike tolerance. There the
// curve's value at the peak is the least-squares line through the window's other rows, evaluated
// at the peak's strain; none when the window is whole or holds fewer than two other strains.
std::optional<double> edge_trend_deg(const std::vector<const SeriesRow*>& shear, const SeriesRow* peak) {
  double first = peak->eps_a, last = peak->eps_a;
  for (const SeriesRow* r : shear) {
    first = std::min(first, r->eps_a);
    last = std::max(last, r->eps_a);
  }
  const double x0 = peak->eps_a, half = 0.5 * kPeakWindow;
  if (x0 - half >= first && x0 + half <= last) return std::nullopt;
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const SeriesRow* r : shear) {
    if (r == peak || std::fabs(r->eps_a - x0) > half) continue;
    const double dx = r->eps_a - x0;  // about the peak: the line's value there is its intercept
    n += 1;
    sx += dx;
    sy += r->sin_phi;
    sxx += dx * dx;
    sxy += dx * r->sin_phi;
  }
  const double det = n * sxx - sx * sx;
  if (n < 2 || !(det > 1e-12 * n * sxx)) return std::nullopt;
  const double at_peak = (sxx * sy - sx * sxy) / det;
  return std::asin(std::clamp(at_peak, -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

std::optional<ShearMetrics> shear_metrics(const std::vector<SeriesRow>& rows) {
  std::vector<const SeriesRow*> shear;
  for (const SeriesRow& r : rows)
    if (r.stage == "shear") shear.push_back(&r);
  if (shear.empty()) return std::nullopt;
  ShearMetrics m;
  const SeriesRow* peak = shear.front();
  for (const SeriesRow* r : shear)
    if (r->sin_phi > peak->sin_phi) peak = r;
  const double rad2deg = 180.0 / M_PI;
  m.sin_phi_max = peak->sin_phi;
  m.phi_max_deg = std::asin(std::clamp(peak->sin_phi, -1.0, 1.0)) * rad2deg;
  m.eps_a_at_peak = peak->eps_a;
  for (std::size_t i = 1; i < shear.size(); ++i) {
    const SeriesRow *a = shear[i - 1], *b = shear[i];
    if (a->eps_a <= kDilationStrain && b->eps_a >= kDilationStrain && b->eps_a > a->eps_a) {
      const double w = (kDilationStrain - a->eps_a) / (b->eps_a - a->eps_a);
      m.dilation_at_18 = a->eps_v + w * (b->eps_v - a->eps_v);
      break;
    }
  }
  const double last = shear.back()->eps_a;
  double sum = 0.0;
  int n = 0;
  for (const SeriesRow* r : shear)
    if (r->eps_a >= last - kResidualWindow) {
      sum += r->sin_phi;
      ++n;
    }
  m.phi_residual_deg = n ? std::asin(std::clamp(sum / n, -1.0, 1.0)) * rad2deg : 0.0;
  // The window around each row, by eps_a (the shear rows come in strain order; a row out of order
  // only widens or narrows one window).
  double best = -1.0;
  std::size_t lo = 0, hi = 0;
  double window_sum = 0.0;
  for (std::size_t i = 0; i < shear.size(); ++i) {
    const double x = shear[i]->eps_a;
    while (hi < shear.size() && shear[hi]->eps_a <= x + 0.5 * kPeakWindow) window_sum += shear[hi++]->sin_phi;
    while (lo < hi && shear[lo]->eps_a < x - 0.5 * kPeakWindow) window_sum -= shear[lo++]->sin_phi;
    if (hi > lo) best = std::max(best, window_sum / static_cast<double>(hi - lo));
  }
  m.phi_max_smoothed_deg = std::asin(std::clamp(best, -1.0, 1.0)) * rad2deg;
  m.phi_peak_trend_deg = edge_trend_deg(shear, peak);
  m.eps_a_final = last;
  m.eps_v_final = shear.back()->eps_v;
  return m;
}

std::string peak_spike_reason(const ShearMetrics& m) {
  // Where the peak's window is cut by an end, the curve's own value there is its trend, and a peak
  // on the trend (a monotone rise into the last row) is the curve's: only a sample standing above
  // both the smoothed peak and that trend is a spike.
  const bool by_trend = m.phi_peak_trend_deg && *m.phi_peak_trend_deg > m.phi_max_smoothed_deg;
  const double curve = by_trend ? *m.phi_peak_trend_deg : m.phi_max_smoothed_deg;
  if (!(m.phi_max_deg - curve > kSpikeTolerance)) return {};
  char buf[500];
  if (by_trend)
    std::snprintf(buf, sizeof buf,
                  "the peak is a spike: phi_max %.1f deg (one sample at eps_a %.4f, within %.2f %% of axial strain of an "
                  "end of the shear) against %.1f deg for the trend of the sin(phi) rows beside it, more than %.0f deg "
                  "apart: noise of the stress measurement, not the specimen's strength",
                  m.phi_max_deg, m.eps_a_at_peak, 50.0 * kPeakWindow, curve, kSpikeTolerance);
  else
    std::snprintf(buf, sizeof buf,
                  "the peak is a spike: phi_max %.1f deg (one sample at eps_a %.4f) against %.1f deg for the sin(phi) "
                  "curve's mean over %.1f %% of axial strain, more than %.0f deg apart: noise of the stress "
                  "measurement, not the specimen's strength",
                  m.phi_max_deg, m.eps_a_at_peak, m.phi_max_smoothed_deg, 100.0 * kPeakWindow, kSpikeTolerance);
  return buf;
}

void write_shear_metrics(const ShearMetrics& m, nlohmann::ordered_json& j) {
  j["sin_phi_max"] = m.sin_phi_max;
  j["phi_max_deg"] = m.phi_max_deg;
  j["eps_a_at_peak"] = m.eps_a_at_peak;
  j["phi_max_smoothed_deg"] = m.phi_max_smoothed_deg;
  j["phi_peak_trend_deg"] = m.phi_peak_trend_deg ? nlohmann::ordered_json(*m.phi_peak_trend_deg) : nlohmann::ordered_json(nullptr);
  j["dilation_at_18"] = m.dilation_at_18 ? nlohmann::ordered_json(*m.dilation_at_18) : nlohmann::ordered_json(nullptr);
  j["phi_residual_deg"] = m.phi_residual_deg;
  j["eps_a_final"] = m.eps_a_final;
  j["eps_v_final"] = m.eps_v_final;
}

}  // namespace clump2d
