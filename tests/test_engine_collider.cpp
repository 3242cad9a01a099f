// The Verlet collider's pair list against brute force (every element pair of different grains
// within r_a + r_b + skin must be listed, none other), and the scene reader's initial-overlap
// check. Includes the configuration that exposed the cell-size bug (cells of span/(floor+1),
// narrower than the range: a pair two cells apart was never found).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <utility>


#include "core/input_error.hpp"
#include "engine_test_util.hpp"
#include "plugin/verlet_collider.hpp"
#include "state_patch_util.hpp"

namespace {
// The collider's declared default skin factor (the scenes here do not set it).
double default_skin_factor() {
  for (const clump2d::ParamSpec& p : clump2d::VerletCollider::param_specs())
    if (p.name == "skin_factor") return *p.default_number;
  return -1.0;
}
}  // namespace

namespace clump2d {
namespace {

using test::num;

std::string engines(const std::string& collider_keys = "") {
  return "[[engine]]\ntype = \"verlet_collider\"\n" + collider_keys + "[[engine]]\ntype = \"linear_spring\"\nkn = 1e6\nks = 1e6\nmu = 0.0\n"
         "[[engine]]\ntype = \"leapfrog\"\n";
}

std::string disc(double x, double y, double r) {
  return "[[grain]]\nelements = [[" + num(x) + ", " + num(y) + ", " + num(r) + "]]\n";
}

TEST(EngineCollider, PairTwoCellsApartWithinRangeIsListed) {
  // r = 1 cm, skin 0.3 r: range R = 2r + skin = 2.3 cm. Span 2.5 R along x (the two far discs at
  // y = 1 m only set the span); the discs at 0.8 R and 1.7 R are 0.9 R apart: not touching
  // (0.9 R = 2.07 cm > 2 r) but within range, so they must be a listed pair.
  const double r = 0.01, range = 2.3 * r;
  const std::string toml = "[scene]\ndt = 1e-6\nsteps = 1\n" + disc(0.0, 1.0, r) + disc(0.8 * range, 0.0, r) +
                           disc(1.7 * range, 0.0, r) + disc(2.5 * range, 1.0, r) + engines("skin_factor = 0.3\n");
  LoadedScene l = test::load(toml);
  setup_engines(l.scene);
  ASSERT_EQ(l.scene.pairs.size(), 1u);
  EXPECT_EQ(l.scene.pairs[0].a, 1);
  EXPECT_EQ(l.scene.pairs[0].b, 2);
}

TEST(EngineCollider, InitialOverlapTwoCellsApartIsReported) {
  // Same layout with the cell size of the overlap check (2 r): discs 0.9 x 2r apart overlap.
  const double r = 0.01, cs = 2.0 * r;
  const std::string toml = "[scene]\ndt = 1e-6\nsteps = 1\n" + disc(0.0, 1.0, r) + disc(0.8 * cs, 0.0, r) +
                           disc(1.7 * cs, 0.0, r) + disc(2.5 * cs, 1.0, r) + engines();
  try {
    test::load(toml);
    FAIL() << "overlapping grains 1 and 2 were not reported";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grains 1 and 2 overlap"), std::string::npos) << e.what();
  }
}

TEST(EngineCollider, RandomDiscsMatchBruteForce) {
  std::mt19937_64 rng(12345);
  for (int trial = 0; trial < 40; ++trial) {
    std::uniform_real_distribution<double> pos(0.0, 0.05 + 0.01 * trial), rad(0.002, 0.006);
    std::string toml = "[scene]\ndt = 1e-6\nsteps = 1\nallow_initial_overlap = true\n";
    const int n = 30 + trial;
    for (int i = 0; i < n; ++i) toml += disc(pos(rng), pos(rng), rad(rng));
    toml += engines();
    LoadedScene l = test::load(toml);
    Scene& s = l.scene;
    setup_engines(s);
    double rmax = 0.0;
    for (double r : s.elements.radius) rmax = std::max(rmax, r);
    const double skin = default_skin_factor() * rmax;  // the collider's default
    std::set<std::pair<int, int>> expected, listed;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) {
        const double d = std::hypot(s.elements.wx[b] - s.elements.wx[a], s.elements.wy[b] - s.elements.wy[a]);
        if (d < s.elements.radius[a] + s.elements.radius[b] + skin) expected.insert({a, b});
      }
    for (const ElementPair& p : s.pairs) listed.insert({p.a, p.b});
    EXPECT_EQ(listed, expected) << "trial " << trial;
  }
}

TEST(EngineCollider, PeriodicInitialOverlapAcrossTheBoundaryIsReported) {
  // Two 1 cm discs 1 cm apart through the x boundary of a 0.2 m periodic cell: they overlap by
  // half a radius, which the reader must report like any other overlap.
  const double r = 0.01;
  const std::string toml = "[scene]\ndt = 1e-6\nsteps = 1\n[cell]\nperiodic = true\nsize = [0.2, 0.2]\n" +
                           disc(0.005, 0.1, r) + disc(0.195, 0.1, r) + disc(0.1, 0.05, r) + disc(0.1, 0.15, r) +
                           engines();
  try {
    test::load(toml);
    FAIL() << "the overlap through the periodic boundary was not reported";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grains 0 and 1 overlap"), std::string::npos) << e.what();
  }
}

TEST(EngineCollider, PeriodicRandomDiscsMatchBruteForceNearestImage) {
  std::mt19937_64 rng(777);
  for (int trial = 0; trial < 20; ++trial) {
    const double lx = 0.1 + 0.01 * trial, ly = 0.12;
    std::uniform_real_distribution<double> ux(0.0, lx), uy(0.0, ly), rad(0.002, 0.006);
    std::string toml = "[scene]\ndt = 1e-6\nsteps = 1\nallow_initial_overlap = true\n[cell]\nperiodic = true\nsize = [" +
                       num(lx) + ", " + num(ly) + "]\n";
    const int n = 40;
    for (int i = 0; i < n; ++i) toml += disc(ux(rng), uy(rng), rad(rng));
    toml += engines();
    LoadedScene l = test::load(toml);
    Scene& s = l.scene;
    setup_engines(s);
    double rmax = 0.0;
    for (double r : s.elements.radius) rmax = std::max(rmax, r);
    const double skin = default_skin_factor() * rmax;
    std::set<std::pair<int, int>> expected, listed;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) {
        double dx = s.elements.wx[b] - s.elements.wx[a], dy = s.elements.wy[b] - s.elements.wy[a];
        dx -= lx * std::round(dx / lx);  // nearest image in a rectangular cell
        dy -= ly * std::round(dy / ly);
        if (std::hypot(dx, dy) < s.elements.radius[a] + s.elements.radius[b] + skin) expected.insert({a, b});
      }
    for (const ElementPair& p : s.pairs) {
      listed.insert({p.a, p.b});
      // The stored image must be the near one.
      const Vec2 img = s.image_offset(p.image_x, p.image_y);
      const double d = std::hypot(s.elements.wx[p.b] + img.x - s.elements.wx[p.a], s.elements.wy[p.b] + img.y - s.elements.wy[p.a]);
      EXPECT_LT(d, s.elements.radius[p.a] + s.elements.radius[p.b] + skin) << "trial " << trial;
    }
    EXPECT_EQ(listed, expected) << "trial " << trial;
  }
}

}  // namespace
}  // namespace clump2d

namespace clump2d {
namespace {

// Radius ratio 1:10 in a moving periodic packing: the Verlet list (cell size set by the largest
// element, skin a fraction of it) must never miss an overlap, checked against brute force (nearest
// image) every 25 steps while the discs move and collide for 4000 steps.
TEST(EngineCollider, RadiusRatioTenMovingDiscsNeverMissAnOverlap) {
  std::mt19937_64 rng(4242);
  const double lx = 0.2, ly = 0.2;
  std::uniform_real_distribution<double> ux(0.0, lx), uy(0.0, ly), rad(0.001, 0.01), vel(-2.0, 2.0);
  std::string toml = "[scene]\ndt = 2e-6\nsteps = 1\nallow_initial_overlap = true\n[cell]\nperiodic = true\nsize = [" +
                     num(lx) + ", " + num(ly) + "]\n";
  const int n = 80;
  for (int i = 0; i < n; ++i) {
    toml += "[[grain]]\nelements = [[" + num(ux(rng)) + ", " + num(uy(rng)) + ", " + num(rad(rng)) + "]]\n";
    toml += "velocity = [" + num(vel(rng)) + ", " + num(vel(rng)) + "]\n";
  }
  toml += engines();
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  setup_engines(s);
  double rmin = 1.0, rmax = 0.0;
  for (double r : s.elements.radius) {
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  ASSERT_GT(rmax / rmin, 7.0);  // the draw really spans (nearly) a decade
  long long checked_overlaps = 0;
  for (int round = 0; round < 160; ++round) {
    advance(s, 25);
    std::set<std::pair<int, int>> listed;
    for (const ElementPair& p : s.pairs) listed.insert({p.a, p.b});
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) {
        double dx = s.elements.wx[b] - s.elements.wx[a], dy = s.elements.wy[b] - s.elements.wy[a];
        const Vec2 red = s.cell.h.inverse() * Vec2{dx, dy};
        const Vec2 img = s.image_offset(-static_cast<int>(std::lround(red.x)), -static_cast<int>(std::lround(red.y)));
        dx += img.x;
        dy += img.y;
        if (std::hypot(dx, dy) < s.elements.radius[a] + s.elements.radius[b]) {
          ++checked_overlaps;
          EXPECT_TRUE(listed.count({a, b})) << "overlap " << a << "-" << b << " missing at step " << s.step;
        }
      }
  }
  EXPECT_GT(checked_overlaps, 0);  // the test saw contacts, so it could fail
}

// A checkpointed reference position that is NaN would never be farther than the skin from the
// grain (every comparison with NaN is false): the list would never rebuild, and contacts made
// after the resume would be missed without a word. The load refuses it.
TEST(EngineCollider, LoadRefusesANonFiniteReferencePosition) {
  const std::string toml = "[scene]\ndt = 1e-6\nsteps = 1\n" + disc(0.0, 0.0, 0.01) + disc(0.05, 0.0, 0.01) + engines();
  LoadedScene l = test::load(toml);
  setup_engines(l.scene);
  Engine& collider = *l.scene.engines[0];
  ASSERT_EQ(collider.type(), "verlet_collider");
  auto load = [&](double value) {  // at ref_x[1]: after the count and ref_x[0]
    return test::load_patched([&](StateWriter& w) { collider.save_state(w); }, 8 + 8, value,
                              [&](StateReader& r) { collider.load_state(r); });
  };
  EXPECT_EQ(load(0.05), "");
  EXPECT_NE(load(std::numeric_limits<double>::quiet_NaN()).find("verlet_collider.ref_x[1] is not finite"), std::string::npos);
}

}  // namespace
}  // namespace clump2d
