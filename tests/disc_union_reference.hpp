// The disc-union tests' independent references (tests/test_disc_union*.cpp): a shifted midpoint
// grid, the two-disc lens formulas, and the test configurations.
#pragma once

#include "geometry/disc_union.hpp"
#include <gtest/gtest.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

namespace disc_union_reference {


using clump2d::Circle;
using clump2d::disc_union_outline;
using clump2d::disc_union_properties;
using clump2d::UnionProperties;
constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Reference: midpoint grid. Independent of the library (point-in-disc tests only).
struct GridEstimate {
  double area = 0.0;   // m^2
  double cx = 0.0;     // m
  double cy = 0.0;     // m
  double polar = 0.0;  // m^4, about the centroid
};

// n x n square cells over a square covering the discs' bounding box, the whole lattice shifted by
// (ux, uy) cells (ux, uy in [0, 1)); a cell counts if its midpoint lies strictly inside some disc.
// For a uniformly random shift, E[h^2 sum f(midpoints)] is exactly the integral of f over the
// union, so the shifted grid is an unbiased estimator and the spread over shifts measures its error.
inline GridEstimate grid_estimate(const std::vector<Circle>& circles, int n, double ux, double uy) {
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Circle& c : circles) {
    xmin = std::min(xmin, c.x - c.r);
    xmax = std::max(xmax, c.x + c.r);
    ymin = std::min(ymin, c.y - c.r);
    ymax = std::max(ymax, c.y + c.r);
  }
  const double side = 1.01 * std::max(xmax - xmin, ymax - ymin);   // m
  const double ox = 0.5 * (xmin + xmax), oy = 0.5 * (ymin + ymax);  // m, sums taken about here
  const double h = side / n;                                         // m, cell size
  const double x0 = ox - 0.5 * side - ux * h, y0 = oy - 0.5 * side - uy * h;
  double count = 0.0, sx = 0.0, sy = 0.0, sr2 = 0.0;
  std::vector<double> cxs, hw;
  for (int j = 0; j <= n; ++j) {  // n + 1 rows and columns: the shift must not uncover an edge
    const double y = y0 + (j + 0.5) * h;
    // Half-widths of each disc's chord at this row; a midpoint is inside iff |x - cx| < hw.
    cxs.clear();
    hw.clear();
    for (const Circle& c : circles) {
      const double dy = y - c.y;
      if (dy * dy < c.r * c.r) {
        cxs.push_back(c.x);
        hw.push_back(std::sqrt(c.r * c.r - dy * dy));
      }
    }
    if (cxs.empty()) continue;
    double rc = 0.0, rsx = 0.0, rsr2 = 0.0;
    const double yl = y - oy;
    for (int i = 0; i <= n; ++i) {
      const double x = x0 + (i + 0.5) * h;
      bool inside = false;
      for (std::size_t k = 0; k < cxs.size() && !inside; ++k) inside = std::abs(x - cxs[k]) < hw[k];
      if (!inside) continue;
      const double xl = x - ox;
      rc += 1.0;
      rsx += xl;
      rsr2 += xl * xl + yl * yl;
    }
    count += rc;
    sx += rsx;
    sy += rc * yl;
    sr2 += rsr2;
  }
  const double cell = h * h;  // m^2
  GridEstimate g;
  g.area = count * cell;
  const double gx = sx * cell / g.area, gy = sy * cell / g.area;
  g.cx = ox + gx;
  g.cy = oy + gy;
  g.polar = sr2 * cell - g.area * (gx * gx + gy * gy);
  return g;
}

// Mean and standard error of the mean over `shifts` grids with pseudo-random lattice shifts.
struct GridStats {
  GridEstimate mean, stderr_;
};
inline GridStats grid_stats(const std::vector<Circle>& circles, int n, int shifts) {
  std::mt19937 gen(12345u + static_cast<unsigned>(n));
  auto u = [&gen]() { return static_cast<double>(gen()) / 4294967296.0; };
  std::vector<GridEstimate> g;
  for (int k = 0; k < shifts; ++k) {
    const double ux = u(), uy = u();
    g.push_back(grid_estimate(circles, n, ux, uy));
  }
  GridStats s;
  auto stat = [&](double GridEstimate::*f, double& mean, double& se) {
    double m = 0.0;
    for (const GridEstimate& e : g) m += e.*f;
    m /= shifts;
    double v = 0.0;
    for (const GridEstimate& e : g) v += (e.*f - m) * (e.*f - m);
    mean = m;
    se = std::sqrt(v / (shifts - 1) / shifts);
  };
  stat(&GridEstimate::area, s.mean.area, s.stderr_.area);
  stat(&GridEstimate::cx, s.mean.cx, s.stderr_.cx);
  stat(&GridEstimate::cy, s.mean.cy, s.stderr_.cy);
  stat(&GridEstimate::polar, s.mean.polar, s.stderr_.polar);
  return s;
}

// Compares the exact result with 16 shifted midpoint grids of n/2 and of n cells per side. The
// tolerance is 5 standard errors of the grid mean (Student t with 15 degrees of freedom: a false
// failure has probability ~2e-4 per check), floored at 1e-12 relative. Convergence is shown by
// the fine grid's standard error being smaller than the coarse one's (boundary-cell noise falls
// as h^1.5, so the expected ratio is ~2.8).
inline void expect_matches_grid(const std::vector<Circle>& circles, const UnionProperties& p, int n,
                         const char* label) {
  constexpr int kShifts = 16;
  constexpr double kSigmas = 5.0;
  const GridStats coarse = grid_stats(circles, n / 2, kShifts);
  const GridStats fine = grid_stats(circles, n, kShifts);
  const double length = std::sqrt(p.area);  // m, scale for centroid floors
  struct Row {
    const char* name;
    double exact, GridEstimate::*f;
    double scale;
  };
  for (const Row& r : {Row{"area", p.area, &GridEstimate::area, p.area},
                       Row{"cx", p.centroid_x, &GridEstimate::cx, length},
                       Row{"cy", p.centroid_y, &GridEstimate::cy, length},
                       Row{"J", p.polar_moment, &GridEstimate::polar, p.polar_moment}}) {
    const double err_c = std::abs(r.exact - coarse.mean.*r.f), se_c = coarse.stderr_.*r.f;
    const double err_f = std::abs(r.exact - fine.mean.*r.f), se_f = fine.stderr_.*r.f;
    std::printf("[%s] %-4s exact %.12f | grid %d: %.12f err %.2e se %.2e | grid %d: %.12f err %.2e se %.2e (%.1f se)\n",
                label, r.name, r.exact, n / 2, coarse.mean.*r.f, err_c, se_c, n, fine.mean.*r.f, err_f,
                se_f, err_f / se_f);
    const double floor = 1e-12 * r.scale;
    EXPECT_LE(err_c, kSigmas * se_c + floor) << label << " " << r.name << " vs grid " << n / 2;
    EXPECT_LE(err_f, kSigmas * se_f + floor) << label << " " << r.name << " vs grid " << n;
    EXPECT_LT(se_f, se_c) << label << " " << r.name << ": the grid does not converge";
  }
}

// ---------------------------------------------------------------------------------------------
// Reference: two discs, disc 1 at (0, 0) radius r1, disc 2 at (d, 0) radius r2, crossing.
// The lens is the segment of disc 1 beyond the common chord (half-angle a1 seen from c1) plus
// the segment of disc 2 on the other side (half-angle a2 seen from c2). A segment of radius r and
// half-angle a has (valid for all a in (0, pi), also past the half disc):
//   area   r^2 (a - sin a cos a)
//   centroid at 2 r sin^3 a / (3 (a - sin a cos a)) from the centre, along the axis
//   polar moment about the centre  r^4/4 [2a - 2 sin a cos^3 a - (2/3) sin^3 a cos a]
// (the last from integrating rho^3 over rho in [r cos a / cos t, r], t in [-a, a]).
struct TwoDisc {
  double area, cx, polar;
};
inline TwoDisc two_disc_exact(double r1, double r2, double d) {
  const double xc = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);  // m, chord position from c1
  const double a1 = std::acos(xc / r1), a2 = std::acos((d - xc) / r2);
  auto seg_area = [](double r, double a) { return r * r * (a - std::sin(a) * std::cos(a)); };
  auto seg_dist = [](double r, double a) {
    return 2.0 * r * std::pow(std::sin(a), 3) / (3.0 * (a - std::sin(a) * std::cos(a)));
  };
  auto seg_polar = [](double r, double a) {
    const double s = std::sin(a), c = std::cos(a);
    return std::pow(r, 4) / 4.0 * (2.0 * a - 2.0 * s * c * c * c - 2.0 / 3.0 * s * s * s * c);
  };
  const double A1 = seg_area(r1, a1), A2 = seg_area(r2, a2);
  const double g1 = seg_dist(r1, a1), g2 = seg_dist(r2, a2);  // g2 measured towards -x from c2
  const double lens_area = A1 + A2;
  const double lens_sx = A1 * g1 + A2 * (d - g2);
  // Segment 2 moved from its centre P = (d, 0) to the origin: J_O = J_P + 2 d S_P,x + A d^2,
  // with S_P,x = -A2 g2 its first moment about P.
  const double lens_jo = seg_polar(r1, a1) + seg_polar(r2, a2) - 2.0 * d * A2 * g2 + A2 * d * d;
  TwoDisc t;
  t.area = kPi * r1 * r1 + kPi * r2 * r2 - lens_area;
  const double sx = kPi * r2 * r2 * d - lens_sx;
  t.cx = sx / t.area;
  const double jo = kPi * std::pow(r1, 4) / 2.0 + kPi * std::pow(r2, 4) / 2.0 + kPi * r2 * r2 * d * d - lens_jo;
  t.polar = jo - t.area * t.cx * t.cx;
  return t;
}

// Lens area by the textbook formula (independent of the segment decomposition above).
inline double lens_area_formula(double r1, double r2, double d) {
  return r1 * r1 * std::acos((d * d + r1 * r1 - r2 * r2) / (2 * d * r1)) +
         r2 * r2 * std::acos((d * d + r2 * r2 - r1 * r1) / (2 * d * r2)) -
         0.5 * std::sqrt((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2));
}

// Lens centroid by 1-D quadrature along the axis (composite Simpson, height = 2 min of the two
// half-chords); an independent check of the segment-centroid formula.
inline double lens_centroid_quadrature(double r1, double r2, double d) {
  const double lo = d - r2, hi = r1;
  const int n = 200000;  // even
  const double h = (hi - lo) / n;
  double m0 = 0.0, m1 = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double x = lo + k * h;
    const double w = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    const double h1 = std::sqrt(std::max(0.0, r1 * r1 - x * x));
    const double h2 = std::sqrt(std::max(0.0, r2 * r2 - (x - d) * (x - d)));
    const double height = 2.0 * std::min(h1, h2);
    m0 += w * height;
    m1 += w * height * x;
  }
  return m1 / m0;
}

// The brief's trimer: three unit discs.
inline std::vector<Circle> trimer() { return {{0.0, 0.0, 1.0}, {1.0, 0.0, 1.0}, {0.5, 0.8, 1.0}}; }

// Ten overlapping discs with radii 0.1 .. 1.0 m (ratio exactly 1:10, geometric spacing), each
// centred at a random angle from a random earlier disc at 0.9 (r_prev + r_new) x U(0.3, 1), so
// that it overlaps that disc and the union is connected. std::mt19937's output sequence is fixed
// by the standard, so the configuration is the same on every platform (distributions are not).
inline std::vector<Circle> random_ten() {
  std::mt19937 gen(20240611u);
  auto u = [&gen]() { return static_cast<double>(gen()) / 4294967296.0; };
  std::vector<Circle> c;
  for (int k = 0; k < 10; ++k) {
    const double r = 0.1 * std::pow(10.0, k / 9.0);
    if (c.empty()) {
      c.push_back({0.0, 0.0, r});
      continue;
    }
    const Circle& p = c[static_cast<std::size_t>(u() * static_cast<double>(c.size()))];
    const double ang = 2.0 * kPi * u();
    const double dist = 0.9 * (p.r + r) * (0.3 + 0.7 * u());
    c.push_back({p.x + dist * std::cos(ang), p.y + dist * std::sin(ang), r});
  }
  return c;
}

// Eight discs of radius 0.5 m on a circle of radius 1.2 m: neighbours 0.918 m apart overlap, and
// the centre (1.2 m from every centre) is uncovered, so the union has a hole.
inline std::vector<Circle> ring_with_hole() {
  std::vector<Circle> c;
  for (int k = 0; k < 8; ++k) {
    const double a = 2.0 * kPi * k / 8.0;
    c.push_back({1.2 * std::cos(a), 1.2 * std::sin(a), 0.5});
  }
  return c;
}

// ---------------------------------------------------------------------------------------------

}  // namespace disc_union_reference
