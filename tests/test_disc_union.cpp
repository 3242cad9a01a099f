// Tests for the exact disc-union geometry (geometry/disc_union.hpp).
//
// Order: analytic cases first (one disc, two-disc lens, containment / identity / tangency), then
// cases with no closed form (trimer, 10 random discs, a ring enclosing a hole) against a midpoint
// grid whose own error is measured by comparing two resolutions, then invariances and the outline.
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

namespace {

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
GridEstimate grid_estimate(const std::vector<Circle>& circles, int n, double ux, double uy) {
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
GridStats grid_stats(const std::vector<Circle>& circles, int n, int shifts) {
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
void expect_matches_grid(const std::vector<Circle>& circles, const UnionProperties& p, int n,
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
TwoDisc two_disc_exact(double r1, double r2, double d) {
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
double lens_area_formula(double r1, double r2, double d) {
  return r1 * r1 * std::acos((d * d + r1 * r1 - r2 * r2) / (2 * d * r1)) +
         r2 * r2 * std::acos((d * d + r2 * r2 - r1 * r1) / (2 * d * r2)) -
         0.5 * std::sqrt((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2));
}

// Lens centroid by 1-D quadrature along the axis (composite Simpson, height = 2 min of the two
// half-chords); an independent check of the segment-centroid formula.
double lens_centroid_quadrature(double r1, double r2, double d) {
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
std::vector<Circle> trimer() { return {{0.0, 0.0, 1.0}, {1.0, 0.0, 1.0}, {0.5, 0.8, 1.0}}; }

// Ten overlapping discs with radii 0.1 .. 1.0 m (ratio exactly 1:10, geometric spacing), each
// centred at a random angle from a random earlier disc at 0.9 (r_prev + r_new) x U(0.3, 1), so
// that it overlaps that disc and the union is connected. std::mt19937's output sequence is fixed
// by the standard, so the configuration is the same on every platform (distributions are not).
std::vector<Circle> random_ten() {
  std::mt19937 gen(20240611u);
  auto u = [&gen]() { return static_cast<double>(gen()) / 4294967296.0; };
  std::vector<Circle> c;
  for (int k = 0; k < 10; ++k) {
    const double r = 0.1 * std::pow(10.0, k / 9.0);
    if (c.empty()) {
      c.push_back({0.0, 0.0, r});
      continue;
    }
    const Circle& p = c[static_cast<std::size_t>(u() * c.size())];
    const double ang = 2.0 * kPi * u();
    const double dist = 0.9 * (p.r + r) * (0.3 + 0.7 * u());
    c.push_back({p.x + dist * std::cos(ang), p.y + dist * std::sin(ang), r});
  }
  return c;
}

// Eight discs of radius 0.5 m on a circle of radius 1.2 m: neighbours 0.918 m apart overlap, and
// the centre (1.2 m from every centre) is uncovered, so the union has a hole.
std::vector<Circle> ring_with_hole() {
  std::vector<Circle> c;
  for (int k = 0; k < 8; ++k) {
    const double a = 2.0 * kPi * k / 8.0;
    c.push_back({1.2 * std::cos(a), 1.2 * std::sin(a), 0.5});
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
TEST(DiscUnion, OneDiscIsExact) {
  const double r = 0.25, x = 0.3, y = -0.7;  // m
  const UnionProperties p = disc_union_properties({{x, y, r}});
  EXPECT_NEAR(p.area, kPi * r * r, 1e-12 * kPi * r * r);
  EXPECT_NEAR(p.centroid_x, x, 1e-12 * std::abs(x));
  EXPECT_NEAR(p.centroid_y, y, 1e-12 * std::abs(y));
  EXPECT_NEAR(p.polar_moment, kPi * std::pow(r, 4) / 2.0, 1e-12 * kPi * std::pow(r, 4) / 2.0);
  ASSERT_EQ(p.boundary.size(), 1u);
  EXPECT_EQ(p.boundary[0].circle, 0);
  EXPECT_NEAR(p.boundary[0].end - p.boundary[0].start, 2.0 * kPi, 1e-15);
}

TEST(DiscUnion, TwoOverlappingDiscsMatchLensFormula) {
  struct Case {
    double r1, r2, d;
  };
  // Equal discs; unequal with the chord between the centres; unequal with the chord behind the
  // small disc's centre (its segment is more than a half disc).
  for (const Case& k : {Case{1.0, 1.0, 1.2}, Case{1.0, 0.4, 1.1}, Case{1.0, 0.5, 0.8}}) {
    const TwoDisc ref = two_disc_exact(k.r1, k.r2, k.d);
    const double lens = lens_area_formula(k.r1, k.r2, k.d);
    const double area_sum_minus_lens = kPi * (k.r1 * k.r1 + k.r2 * k.r2) - lens;
    const double lens_cx_quad = lens_centroid_quadrature(k.r1, k.r2, k.d);
    const double lens_area_q = kPi * (k.r1 * k.r1 + k.r2 * k.r2) - ref.area;
    const double cx_quad = (kPi * k.r2 * k.r2 * k.d - lens_area_q * lens_cx_quad) / area_sum_minus_lens;

    // Place the pair off-axis and rotated to exercise every term of the arc integrals: centre 1 at
    // (0.4, -0.3), the axis at 0.6 rad. The analytic results are rotated accordingly.
    const double ux = std::cos(0.6), uy = std::sin(0.6), bx = 0.4, by = -0.3;
    const UnionProperties p =
        disc_union_properties({{bx, by, k.r1}, {bx + k.d * ux, by + k.d * uy, k.r2}});
    std::printf("[lens r1=%g r2=%g d=%g] area %.15f (sum-lens %.15f) cx_axis %.15f (segments %.15f, quadrature %.15f) J %.15f (analytic %.15f)\n",
                k.r1, k.r2, k.d, p.area, area_sum_minus_lens,
                (p.centroid_x - bx) * ux + (p.centroid_y - by) * uy, ref.cx, cx_quad, p.polar_moment, ref.polar);
    EXPECT_NEAR(p.area, area_sum_minus_lens, 1e-12 * p.area);
    EXPECT_NEAR(p.area, ref.area, 1e-12 * p.area);
    // Centroid on the axis through both centres, at the analytic distance from centre 1.
    EXPECT_NEAR(p.centroid_x, bx + ref.cx * ux, 1e-12);
    EXPECT_NEAR(p.centroid_y, by + ref.cx * uy, 1e-12);
    // Simpson on the sqrt endpoints converges only as n^-1.5: 1e-8 m is its error, not ours.
    EXPECT_NEAR(ref.cx, cx_quad, 1e-8);
    EXPECT_NEAR(p.polar_moment, ref.polar, 1e-12 * p.polar_moment);
    expect_matches_grid({{bx, by, k.r1}, {bx + k.d * ux, by + k.d * uy, k.r2}}, p, 4000, "lens grid");
  }
}

TEST(DiscUnion, DiscInsideAnotherIsTheBigDisc) {
  // Strictly inside, and internally tangent at (1, 0).
  for (const Circle small : {Circle{0.3, 0.2, 0.5}, Circle{0.5, 0.0, 0.5}}) {
    const UnionProperties p = disc_union_properties({small, {0.0, 0.0, 1.0}});
    EXPECT_NEAR(p.area, kPi, 1e-13);
    EXPECT_NEAR(p.centroid_x, 0.0, 1e-14);
    EXPECT_NEAR(p.centroid_y, 0.0, 1e-14);
    EXPECT_NEAR(p.polar_moment, kPi / 2.0, 1e-13);
    ASSERT_EQ(p.boundary.size(), 1u);
    EXPECT_EQ(p.boundary[0].circle, 1);
  }
}

TEST(DiscUnion, IdenticalDiscsCountOnce) {
  const Circle c{0.7, 0.2, 0.3};
  const Circle c_rounded{0.7 + 1e-15, 0.2, 0.3 * (1.0 + 1e-15)};  // identical up to rounding
  const UnionProperties p = disc_union_properties({c, c, c_rounded});
  EXPECT_NEAR(p.area, kPi * 0.09, 1e-13);
  EXPECT_NEAR(p.centroid_x, 0.7, 1e-14);
  EXPECT_NEAR(p.centroid_y, 0.2, 1e-14);
  EXPECT_NEAR(p.polar_moment, kPi * 0.0081 / 2.0, 1e-14);
  ASSERT_EQ(p.boundary.size(), 1u);
  EXPECT_EQ(p.boundary[0].circle, 0);  // the lowest index represents the copies
}

TEST(DiscUnion, TangentDiscsAreTwoDiscs) {
  // Equal discs touching at (1, 0): J = 2 (pi/2 + pi * 1^2) = 3 pi about the midpoint.
  const UnionProperties p = disc_union_properties({{0.0, 0.0, 1.0}, {2.0, 0.0, 1.0}});
  EXPECT_NEAR(p.area, 2.0 * kPi, 1e-13);
  EXPECT_NEAR(p.centroid_x, 1.0, 1e-14);
  EXPECT_NEAR(p.centroid_y, 0.0, 1e-14);
  EXPECT_NEAR(p.polar_moment, 3.0 * kPi, 1e-12);
  EXPECT_EQ(p.boundary.size(), 2u);
  // Unequal, touching at (1, 0) up to rounding of 1.5 - 0.5.
  const UnionProperties q = disc_union_properties({{0.0, 0.0, 1.0}, {1.5, 0.0, 0.5}});
  const double a = kPi * 1.25, x = kPi * 0.25 * 1.5 / a;
  EXPECT_NEAR(q.area, a, 1e-13);
  EXPECT_NEAR(q.centroid_x, x, 1e-14);
  const double jo = kPi / 2.0 + kPi * 0.0625 / 2.0 + kPi * 0.25 * 2.25;
  EXPECT_NEAR(q.polar_moment, jo - a * x * x, 1e-12);
}

TEST(DiscUnion, TrimerMatchesGridAndMass) {
  const std::vector<Circle> c = trimer();
  const UnionProperties p = disc_union_properties(c);
  expect_matches_grid(c, p, 4000, "trimer");
  // Centroid on the symmetry line x = 0.5.
  EXPECT_NEAR(p.centroid_x, 0.5, 1e-13);
  // Mass per metre of thickness at rho = 1000 kg/m^3: the brief quotes 6312 kg/m; the exact
  // area is 6.312487838856 m^2, i.e. 6312.49 kg/m. Summing the discs would give 9424.78 kg/m.
  const double mass = 1000.0 * p.area;  // kg per metre of thickness
  std::printf("[trimer] area %.12f m^2, mass %.6f kg/m (brief: 6312), sum of discs %.6f kg/m (+%.1f %%)\n",
              p.area, mass, 3000.0 * kPi, 100.0 * (3.0 * kPi / p.area - 1.0));
  EXPECT_NEAR(mass, 6312.0, 0.5);
  EXPECT_NEAR(p.area, 6.312487838856, 1e-11);  // this implementation's value, pinned
}

TEST(DiscUnion, TenRandomDiscsMatchGrid) {
  const std::vector<Circle> c = random_ten();
  const UnionProperties p = disc_union_properties(c);
  expect_matches_grid(c, p, 4000, "random10");
}

TEST(DiscUnion, RingEnclosingHoleMatchesGrid) {
  const std::vector<Circle> c = ring_with_hole();
  const UnionProperties p = disc_union_properties(c);
  expect_matches_grid(c, p, 4000, "ring");
  EXPECT_NEAR(p.centroid_x, 0.0, 1e-13);
  EXPECT_NEAR(p.centroid_y, 0.0, 1e-13);
  // Every disc's inner arc bounds the hole, so 16 arcs: 8 outer, 8 inner.
  EXPECT_EQ(p.boundary.size(), 16u);
  const double e = 1e-5;  // m, chord error of the outline
  const auto rings = disc_union_outline(c, e);
  ASSERT_EQ(rings.size(), 2u);
  // Shoelace areas of the two loops: the outer loop is CCW (> 0), the hole CW (< 0).
  std::vector<double> signed_area;
  for (const auto& ring : rings) {
    double s = 0.0;
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const auto& a = ring[k];
      const auto& b = ring[(k + 1) % ring.size()];
      s += 0.5 * (a.first * b.second - b.first * a.second);
    }
    signed_area.push_back(s);
  }
  std::sort(signed_area.begin(), signed_area.end());
  EXPECT_LT(signed_area[0], 0.0);
  EXPECT_GT(signed_area[1], 0.0);
  // Between a chord of sagitta <= e and its arc lies at most (2/3) e times the arc length, so the
  // polygons' areas are within perimeter * e of the regions they trace.
  double perimeter = 0.0;  // m, outer plus hole
  for (const auto& arc : p.boundary) perimeter += c[static_cast<std::size_t>(arc.circle)].r * (arc.end - arc.start);
  EXPECT_NEAR(signed_area[0] + signed_area[1], p.area, perimeter * e);
  // Filling the hole with a central disc adds exactly the hole's area. Radius 1 m covers the hole
  // (its boundary reaches 0.911 m at the cusps) and stays inside the ring (whose outer boundary is
  // nowhere closer than 1.306 m), so the filled area minus the ring's is the hole loop's area.
  std::vector<Circle> filled = c;
  filled.push_back({0.0, 0.0, 1.0});
  const UnionProperties f = disc_union_properties(filled);
  std::printf("[ring] hole area: filled - ring %.9f, hole loop %.9f m^2\n", f.area - p.area, -signed_area[0]);
  EXPECT_NEAR(f.area - p.area, -signed_area[0], perimeter * e);
}

TEST(DiscUnion, TranslationAndRotationInvariance) {
  const std::vector<Circle> c = random_ten();
  const UnionProperties p = disc_union_properties(c);
  const double th = 0.7, tx = 37.5, ty = -12.25;  // rad, m, m
  std::vector<Circle> moved;
  for (const Circle& k : c) {
    moved.push_back({tx + std::cos(th) * k.x - std::sin(th) * k.y, ty + std::sin(th) * k.x + std::cos(th) * k.y, k.r});
  }
  const UnionProperties q = disc_union_properties(moved);
  std::printf("[invariance] area rel diff %.2e, J rel diff %.2e\n", std::abs(q.area - p.area) / p.area,
              std::abs(q.polar_moment - p.polar_moment) / p.polar_moment);
  EXPECT_NEAR(q.area, p.area, 1e-12 * p.area);
  EXPECT_NEAR(q.polar_moment, p.polar_moment, 1e-12 * p.polar_moment);
  // The centroid moves with the discs.
  EXPECT_NEAR(q.centroid_x, tx + std::cos(th) * p.centroid_x - std::sin(th) * p.centroid_y, 1e-12);
  EXPECT_NEAR(q.centroid_y, ty + std::sin(th) * p.centroid_x + std::cos(th) * p.centroid_y, 1e-12);
  // The order of the circles does not matter either.
  std::vector<Circle> reversed(c.rbegin(), c.rend());
  const UnionProperties r = disc_union_properties(reversed);
  EXPECT_NEAR(r.area, p.area, 1e-13 * p.area);
  EXPECT_NEAR(r.polar_moment, p.polar_moment, 1e-13 * p.polar_moment);
}

TEST(DiscUnion, OutlineLiesOnTheBoundary) {
  for (const std::vector<Circle>& c : {trimer(), random_ten(), ring_with_hole()}) {
    const double e = 1e-3;  // m, chord error
    const auto rings = disc_union_outline(c, e);
    ASSERT_FALSE(rings.empty());
    double worst_on = 0.0, worst_inside = 0.0;
    for (const auto& ring : rings) {
      ASSERT_GE(ring.size(), 3u);
      for (const auto& pt : ring) {
        // On some circle, and not strictly inside any disc (1e-12 m allows for rounding).
        double on = 1e300, inside = 0.0;
        for (const Circle& k : c) {
          const double dist = std::hypot(pt.first - k.x, pt.second - k.y) - k.r;
          on = std::min(on, std::abs(dist));
          inside = std::max(inside, -dist);
        }
        worst_on = std::max(worst_on, on);
        worst_inside = std::max(worst_inside, inside);
      }
      // Chord deviation: the midpoint of each chord is within e of the arc it cuts. For a chord
      // joining two arcs (at a corner of the union) the midpoint is even closer to one of them.
      double worst_chord = 0.0;
      for (std::size_t k = 0; k < ring.size(); ++k) {
        const auto& a = ring[k];
        const auto& b = ring[(k + 1) % ring.size()];
        const double mx = 0.5 * (a.first + b.first), my = 0.5 * (a.second + b.second);
        double dev = 1e300;
        for (const Circle& q : c) dev = std::min(dev, std::abs(std::hypot(mx - q.x, my - q.y) - q.r));
        worst_chord = std::max(worst_chord, dev);
      }
      EXPECT_LE(worst_chord, e * (1.0 + 1e-9));
      EXPECT_GT(worst_chord, 0.5 * e);  // and not grossly oversampled
    }
    EXPECT_LT(worst_on, 1e-12);
    EXPECT_LT(worst_inside, 1e-12);
  }
  // One loop for the trimer.
  EXPECT_EQ(disc_union_outline(trimer(), 1e-3).size(), 1u);
}

// Degenerate meeting points: three unit circles centred 120 degrees apart on the unit circle all
// pass through the origin, and four unit circles at (+-1, 0), (0, +-1) close a hole of zero area
// there (opposite discs are tangent at the origin). Neither may leave slivers or break the loops.
TEST(DiscUnion, CirclesThroughOnePoint) {
  std::vector<Circle> three, four;
  for (int k = 0; k < 3; ++k) three.push_back({std::cos(2.0 * kPi * k / 3.0), std::sin(2.0 * kPi * k / 3.0), 1.0});
  four = {{1.0, 0.0, 1.0}, {0.0, 1.0, 1.0}, {-1.0, 0.0, 1.0}, {0.0, -1.0, 1.0}};
  // Four discs: each pair of neighbours overlaps in a lens of d = sqrt 2; opposite discs only
  // touch, so there is no triple overlap and area = 4 pi - 4 lens.
  const double lens = 2.0 * std::acos(std::sqrt(2.0) / 2.0) - 0.5 * std::sqrt(2.0) * std::sqrt(2.0);
  const UnionProperties p4 = disc_union_properties(four);
  EXPECT_NEAR(p4.area, 4.0 * kPi - 4.0 * lens, 1e-12 * p4.area);
  EXPECT_NEAR(p4.centroid_x, 0.0, 1e-13);
  EXPECT_NEAR(p4.centroid_y, 0.0, 1e-13);
  EXPECT_EQ(p4.boundary.size(), 4u);
  EXPECT_EQ(disc_union_outline(four, 1e-3).size(), 1u);
  expect_matches_grid(four, p4, 4000, "four through origin");
  const UnionProperties p3 = disc_union_properties(three);
  EXPECT_EQ(p3.boundary.size(), 3u);
  EXPECT_EQ(disc_union_outline(three, 1e-3).size(), 1u);
  expect_matches_grid(three, p3, 4000, "three through origin");
}

TEST(DiscUnion, RejectsInvalidInput) {
  EXPECT_THROW(disc_union_properties({}), std::invalid_argument);
  EXPECT_THROW(disc_union_properties({{0.0, 0.0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(disc_union_properties({{0.0, 0.0, -1.0}}), std::invalid_argument);
  EXPECT_THROW(disc_union_properties({{0.0, 0.0, std::nan("")}}), std::invalid_argument);
  EXPECT_THROW(disc_union_properties({{INFINITY, 0.0, 1.0}}), std::invalid_argument);
  EXPECT_THROW(disc_union_outline({{0.0, 0.0, 1.0}}, 0.0), std::invalid_argument);
}

TEST(DiscUnion, Deterministic) {
  const UnionProperties a = disc_union_properties(random_ten());
  const UnionProperties b = disc_union_properties(random_ten());
  EXPECT_EQ(a.area, b.area);
  EXPECT_EQ(a.polar_moment, b.polar_moment);
  EXPECT_EQ(a.centroid_x, b.centroid_x);
}

}  // namespace
