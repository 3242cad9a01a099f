// Tests for the exact disc-union geometry (geometry/disc_union.hpp).
//
// Order: analytic cases first (one disc, two-disc lens, containment / identity / tangency), then
// cases with no closed form (trimer, 10 random discs, a ring enclosing a hole) against a midpoint
// grid whose own error is measured by comparing two resolutions, then invariances and the outline.
#include "disc_union_reference.hpp"

using namespace disc_union_reference;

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
