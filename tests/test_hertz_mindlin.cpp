// Analytic checks of the hertz_mindlin law (plugin/hertz_mindlin.*): the Hertz force-overlap law and
// Mindlin's shear stiffness at one evaluation, Coulomb, and a normal impact of two discs against
// Hertz's closed-form contact time with energy conserved (no damping). The trajectory-level
// comparison with YADE's Law2_ScGeom_MindlinPhys_Mindlin is validation/yade/compare_particles.py
// (ctest yade_particle_hertz_*).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/engine.hpp"
#include "engine_test_util.hpp"
#include "run/runner.hpp"

namespace clump2d {
namespace {

constexpr double kE = 1e9, kNu = 0.3, kT = 0.01;  // Pa, -, m (slab thickness)

// Two discs of radii ra, rb, b at distance d from a along x, b moving at vx toward a.
LoadedScene two_discs(double ra, double rb, double d, double mu, double vx = 0.0, double dt = 1e-7, long long steps = 10) {
  // clang-format off
  const std::string text = R"(
[scene]
density = 2650.0
thickness = )" + test::num(kT) + R"(
dt = )" + test::num(dt) + R"(
steps = )" + std::to_string(steps) + R"(
allow_initial_overlap = true
[[grain]]
elements = [[0.0, 0.0, )" + test::num(ra) + R"(]]
[[grain]]
elements = [[)" + test::num(d) + ", 0.0, " + test::num(rb) + R"(]]
velocity = [)" + test::num(vx) + R"(, 0.0]
[[engine]]
type = "verlet_collider"
[[engine]]
type = "hertz_mindlin"
young = )" + test::num(kE) + R"(
poisson = )" + test::num(kNu) + R"(
mu = )" + test::num(mu) + R"(
[[engine]]
type = "leapfrog"
)";
  // clang-format on
  LoadedScene ls = test::load(text);
  setup_engines(ls.scene);
  ls.scene.engines[0]->step(ls.scene);
  return ls;
}

double e_star() { return kE / (2.0 * (1.0 - kNu * kNu)); }
double r_eq(double ra, double rb) { return ra * rb / (ra + rb); }

void law_step(Scene& s) {
  s.reset_forces();
  s.engines[1]->step(s);
}

TEST(HertzMindlin, NormalForceIsHertzPerUnitThickness) {
  const double ra = 1e-3, rb = 0.8e-3;
  for (double delta : {1e-7, 1e-6, 1e-5}) {
    LoadedScene ls = two_discs(ra, rb, ra + rb - delta, 0.5);
    Scene& s = ls.scene;
    law_step(s);
    // Fn = 4/3 E* sqrt(R) delta^1.5 / t, on b along +x.
    const double fn = 4.0 / 3.0 * e_star() * std::sqrt(r_eq(ra, rb)) * std::pow(delta, 1.5) / kT;
    EXPECT_NEAR(s.pairs[0].normal_force / fn, 1.0, 1e-9) << delta;
    EXPECT_NEAR(s.grains.fx[1] / fn, 1.0, 1e-9);
    EXPECT_NEAR(s.grains.fx[0] / fn, -1.0, 1e-9);
    // Elastic energy 2/5 kno delta^2.5 / t = 2/5 Fn delta.
    EXPECT_NEAR(s.elastic_energy / (0.4 * fn * delta), 1.0, 1e-9);
  }
}

TEST(HertzMindlin, ShearStiffnessIsMindlinsAndCoulombCaps) {
  const double ra = 1e-3, rb = 1e-3, delta = 2e-6;
  LoadedScene ls = two_discs(ra, rb, ra + rb - delta, 100.0);
  Scene& s = ls.scene;
  law_step(s);
  // A tangential velocity of b (no spin) for one step: S = -ks vt dt, with YADE's incident
  // velocity scaled by (r_a + r_b)/d; ks = 2 sqrt(4 R) G / (2 - nu) sqrt(delta) / t.
  s.grains.vy[1] = 0.01;
  law_step(s);
  const double G = kE / (2.0 * (1.0 + kNu)), R = r_eq(ra, rb);
  const double ks = 2.0 * std::sqrt(4.0 * R) * G / (2.0 - kNu) * std::sqrt(delta) / kT;
  const double alpha = (ra + rb) / (ra + rb - delta);
  EXPECT_NEAR(s.pairs[0].shear_force / (-ks * alpha * 0.01 * 1e-7), 1.0, 1e-9);
  // Coulomb: with mu = 0.1 the same increment repeated is capped at mu Fn, and the slip is booked.
  LoadedScene capped = two_discs(ra, rb, ra + rb - delta, 0.1);
  Scene& c = capped.scene;
  law_step(c);
  c.grains.vy[1] = 100.0;
  law_step(c);
  EXPECT_NEAR(std::fabs(c.pairs[0].shear_force), 0.1 * c.pairs[0].normal_force, 1e-9 * c.pairs[0].normal_force);
  EXPECT_GT(c.energy.friction_dissipation, 0.0);
}

// A head-on impact at v: Hertz's contact time t_c = 2.8683 (m*^2 / (R* E*^2 v))^(1/5) with the
// slab's masses (mass per unit thickness x t, as the force is per unit thickness), and a rebound
// at the same speed (no damping), with the energy ledger closed.
TEST(HertzMindlin, NormalImpactMatchesHertzContactTimeAndRebounds) {
  const double r = 1e-3, v = 1.0, dt = 2e-8;
  LoadedScene ls = two_discs(r, r, 2.0 * r + 1e-6, 0.5, -v, dt, 200000);
  Scene& s = ls.scene;
  const double m = s.grains.mass[0] * kT;  // kg, a sphere-slab's mass
  const double m_star = 0.5 * m;
  long long first = -1, last = -1;
  for (long long k = 0; k < 200000; ++k) {
    step_once(s);
    if (s.pairs.size() == 1 && s.pairs[0].touching) {
      if (first < 0) first = s.step;
      last = s.step;
    }
    if (first >= 0 && s.grains.vx[1] > 0.0 && s.pairs[0].touching == 0) break;
  }
  ASSERT_GT(first, 0);
  const double t_contact = static_cast<double>(last - first + 1) * dt;
  const double t_hertz = 2.8683 * std::pow(m_star * m_star / (r_eq(r, r) * e_star() * e_star() * v), 0.2);
  EXPECT_NEAR(t_contact / t_hertz, 1.0, 5e-3) << t_contact << " s vs " << t_hertz << " s";
  // Relative speed after the impact: e = 1 to the integrator's accuracy.
  const double rebound = s.grains.vx[1] - s.grains.vx[0];
  EXPECT_NEAR(rebound / v, 1.0, 1e-4);  // b came in at -v onto a at rest
  const double kinetic0 = 0.5 * s.grains.mass[1] * v * v;
  EXPECT_NEAR(s.kinetic_energy() / kinetic0, 1.0, 1e-4);
}

}  // namespace
}  // namespace clump2d
