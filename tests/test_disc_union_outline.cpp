// The disc union's outline, degenerate configurations, input checks and determinism.
#include "disc_union_reference.hpp"

using namespace disc_union_reference;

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
