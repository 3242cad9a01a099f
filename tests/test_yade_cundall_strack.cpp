// Analytic checks of the yade_cundall_strack law (plugin/yade_cundall_strack.*), one term of YADE's
// Law2_ScGeom_FrictPhys_CundallStrack / ScGeom at a time; the trajectory-level comparison with YADE
// itself is validation/yade/compare_particles.py (ctest yade_particle_*).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/engine.hpp"
#include "engine_test_util.hpp"
#include "run/runner.hpp"

namespace clump2d {
namespace {

// Two unit discs, b at distance d from a along x (overlap 2 - d), law parameters as given.
LoadedScene two_discs(double d, double mu, const std::string& extra = "") {
  // clang-format off
  const std::string text = R"(
[scene]
density = 1000.0
dt = 1e-3
steps = 10
allow_initial_overlap = true
[[grain]]
elements = [[0.0, 0.0, 1.0]]
[[grain]]
elements = [[)" + test::num(d) + R"(, 0.0, 1.0]]
[[engine]]
type = "verlet_collider"
[[engine]]
type = "yade_cundall_strack"
kn = 1e5
ks = 2e4
mu = )" + test::num(mu) + "\n" + extra + R"(
[[engine]]
type = "leapfrog"
)";
  // clang-format on
  LoadedScene ls = test::load(text);
  setup_engines(ls.scene);
  ls.scene.engines[0]->step(ls.scene);  // the collider lists the pair
  return ls;
}

// The law's history of the pair: shear_x, shear_y (N/m), normal_x, normal_y (its history slots).
double* hist(Scene& s) { return s.pair_history_row(0) + s.engines[1]->history_offset(); }

// Evaluates the law once on the current positions and velocities (forces reset first).
void law_step(Scene& s) {
  s.reset_forces();
  s.engines[1]->step(s);
}

TEST(YadeCundallStrack, NormalForceAndNewContactStartsFromZeroShear) {
  LoadedScene ls = two_discs(1.9, 0.5);
  Scene& s = ls.scene;
  ASSERT_EQ(s.pairs.size(), 1u);
  law_step(s);
  const ElementPair& p = s.pairs[0];
  EXPECT_EQ(p.touching, 1u);
  EXPECT_NEAR(p.normal_force, 1e5 * 0.1, 1e-9);
  EXPECT_DOUBLE_EQ(hist(s)[0], 0.0);
  EXPECT_DOUBLE_EQ(hist(s)[1], 0.0);
  EXPECT_NEAR(s.grains.fx[1], 1e4, 1e-9);  // repulsive: b pushed along +x
  EXPECT_NEAR(s.grains.fx[0], -1e4, 1e-9);
}

// ScGeom::rotate: S -= S x (n_old x n): a first-order rotation by sin(phi), magnifying |S| by
// sqrt(1 + sin^2 phi), and not a projection onto the new tangent.
TEST(YadeCundallStrack, ShearVectorRotatesLikeScGeomRotate) {
  LoadedScene ls = two_discs(1.9, 100.0);
  Scene& s = ls.scene;
  law_step(s);
  hist(s)[0] = 0.3;
  hist(s)[1] = 5.0;
  const double phi = 0.05;
  s.grains.x[1] = 1.9 * std::cos(phi);
  s.grains.y[1] = 1.9 * std::sin(phi);
  s.update_all_element_positions();
  law_step(s);
  const double sn = std::sin(phi);  // n_old = (1, 0), n = (cos, sin): n_old x n = sin(phi) along z
  EXPECT_NEAR(hist(s)[0], 0.3 - sn * 5.0, 1e-12);
  EXPECT_NEAR(hist(s)[1], 5.0 + sn * 0.3, 1e-12);
  EXPECT_NEAR(hist(s)[2], std::cos(phi), 1e-15);
  EXPECT_NEAR(hist(s)[3], std::sin(phi), 1e-15);
}

// Coulomb by rescaling the whole vector (direction kept, normal component included).
TEST(YadeCundallStrack, CoulombRescalesTheVector) {
  LoadedScene ls = two_discs(1.9, 0.1);
  Scene& s = ls.scene;
  law_step(s);
  hist(s)[0] = 300.0;
  hist(s)[1] = 4000.0;
  law_step(s);
  const double limit = 0.1 * 1e4;
  EXPECT_NEAR(std::hypot(hist(s)[0], hist(s)[1]), limit, 1e-9);
  EXPECT_NEAR(hist(s)[0] / hist(s)[1], 300.0 / 4000.0, 1e-12);
}

// avoidGranularRatcheting: v_rel = alpha (v_b - v_a) - (w_b r_b + w_a r_a) perp(n),
// alpha = (r_a + r_b) / d, element-centre velocities; increment -ks dt v_t.
TEST(YadeCundallStrack, RatchetingFreeRelativeVelocity) {
  LoadedScene ls = two_discs(1.9, 100.0);
  Scene& s = ls.scene;
  s.grains.vy[1] = 0.2;
  s.grains.omega[0] = 3.0;
  law_step(s);
  const double alpha = 2.0 / 1.9, ks = 2e4, dt = 1e-3;
  const double vt = alpha * 0.2 - 3.0 * 1.0;
  EXPECT_NEAR(hist(s)[1], -ks * dt * vt, 1e-9);
  EXPECT_NEAR(hist(s)[0], 0.0, 1e-12);
}

// With avoid_granular_ratcheting = false: velocities of the material points at the contact point
// (arm r - delta/2), as linear_spring.
TEST(YadeCundallStrack, ContactPointRelativeVelocity) {
  LoadedScene ls = two_discs(1.9, 100.0, "avoid_granular_ratcheting = false");
  Scene& s = ls.scene;
  s.grains.vy[1] = 0.2;
  s.grains.omega[0] = 3.0;
  law_step(s);
  const double ks = 2e4, dt = 1e-3, arm = 1.0 - 0.05;
  const double vt = 0.2 - 3.0 * arm;
  EXPECT_NEAR(hist(s)[1], -ks * dt * vt, 1e-9);
}

// Separation erases the contact: the history is lost and a new contact starts from zero.
TEST(YadeCundallStrack, SeparationErasesHistory) {
  LoadedScene ls = two_discs(1.9, 100.0);
  Scene& s = ls.scene;
  law_step(s);
  ElementPair& p = s.pairs[0];
  hist(s)[1] = 7.0;
  s.grains.x[1] = 2.05;
  s.update_all_element_positions();
  law_step(s);
  EXPECT_EQ(p.touching, 0u);
  EXPECT_DOUBLE_EQ(hist(s)[1], 0.0);
  s.grains.x[1] = 1.95;
  s.update_all_element_positions();
  law_step(s);
  EXPECT_EQ(p.touching, 1u);
  EXPECT_DOUBLE_EQ(hist(s)[1], 0.0);
}

}  // namespace
}  // namespace clump2d
