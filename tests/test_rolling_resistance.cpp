// Analytic checks of rolling_resistance (plugin/rolling_resistance.*): on two discs held at a fixed
// overlap (translation blocked), one spinning, the moment grows on its spring by kr w dt per step
// (kr = ks R^2) until the cap mu_r R Fn and stays there, as a pure couple (the torques cancel, the
// forces are the law's); the energy ledger books the spring and the slip. The trajectory-level
// comparison with LIGGGHTS' rolling_friction epsd2 is LiggghtsParticles.RollingResistance*.
// critical_timestep counts the moment spring: on the same pair its rotation row is exactly
// 2 ks a^2 / I (the tangential spring on the arm a) + 2 kr / I (the moment spring, kr = kr_factor ks R^2).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/engine.hpp"
#include "core/input_error.hpp"
#include "core/scene.hpp"
#include "plugin/critical_timestep.hpp"
#include "engine_test_util.hpp"
#include "run/runner.hpp"

namespace clump2d {
namespace {

constexpr double kKn = 1e6, kKs = 5e5, kMuR = 0.02, kDt = 1e-6;

LoadedScene spinning_pair(bool rolling) {
  // clang-format off
  std::string text = R"(
[scene]
density = 2000.0
dt = 1e-6
steps = 100
allow_initial_overlap = true
[[grain]]
elements = [[0.0, 0.0, 0.001]]
blocked = "xy"
[[grain]]
elements = [[0.00198, 0.0, 0.001]]
blocked = "xy"
spin = 30.0
[[engine]]
type = "verlet_collider"
[[engine]]
type = "linear_spring"
kn = 1e6
ks = 5e5
mu = 0.0
)";
  if (rolling) text += "[[engine]]\ntype = \"rolling_resistance\"\nmu_r = 0.02\n";
  text += "[[engine]]\ntype = \"leapfrog\"\n";
  // clang-format on
  LoadedScene ls = test::load(text);
  setup_engines(ls.scene);
  return ls;
}

TEST(RollingResistance, MomentGrowsOnItsSpringToTheCapAsAPureCouple) {
  LoadedScene ls = spinning_pair(true);
  Scene& s = ls.scene;
  const double R = 0.0005, fn = kKn * 2e-5, kr = kKs * R * R, cap = kMuR * R * fn;
  // Inertia of b: the spin decays under the moment; the moment per step is kr (w_b - w_a) dt.
  double m_expected = 0.0;
  bool capped = false;
  for (int k = 0; k < 3000 && !capped; ++k) {
    const double w_rel = s.grains.omega[1] - s.grains.omega[0];
    step_once(s);
    m_expected += kr * w_rel * kDt;
    if (std::fabs(m_expected) > cap) {
      m_expected = m_expected > 0 ? cap : -cap;
      capped = true;
    }
    // The moment acts as -M on b, +M on a: the torques cancel.
    ASSERT_NEAR(s.grains.torque[1], -m_expected, 1e-12 * cap) << "step " << k;
    ASSERT_NEAR(s.grains.torque[0] + s.grains.torque[1], 0.0, 1e-15);
  }
  EXPECT_TRUE(capped) << "the moment never reached mu_r R Fn = " << cap;
  // At the cap, with b still spinning, the slip dissipates and the spring holds M^2 / (2 kr).
  const double before = s.energy.friction_dissipation;
  for (int k = 0; k < 50; ++k) step_once(s);
  EXPECT_NEAR(std::fabs(s.grains.torque[1]), cap, 1e-12 * cap);
  EXPECT_GT(s.energy.friction_dissipation, before);
  EXPECT_NEAR(s.elastic_energy, 0.5 * fn * fn / kKn + 0.5 * cap * cap / kr, 1e-9 * s.elastic_energy);
}

TEST(RollingResistance, ForcesAreTheLawsAndWithoutItNoMoment) {
  LoadedScene with = spinning_pair(true), without = spinning_pair(false);
  for (int k = 0; k < 20; ++k) {
    step_once(with.scene);
    step_once(without.scene);
  }
  EXPECT_EQ(with.scene.grains.fx[1], without.scene.grains.fx[1]);
  EXPECT_EQ(without.scene.grains.torque[1], 0.0);  // mu = 0, no rolling: no torque at all
  EXPECT_LT(with.scene.grains.torque[1], 0.0);     // resists the positive spin of b
}

// A contact that ends and forms again starts from M = 0: the moment runs in the law's pass, which
// knows a new contact from the pair's touching flag at the last step (the history keeps the old M).
TEST(RollingResistance, AContactFormedAgainStartsFromZeroMoment) {
  LoadedScene ls = spinning_pair(true);
  Scene& s = ls.scene;
  const double R = 0.0005, kr = kKs * R * R;
  for (int k = 0; k < 20; ++k) step_once(s);
  const double m_before = -s.grains.torque[1];
  ASSERT_GT(m_before, 0.0);
  // b moves 0.05 mm away (the elements no longer overlap), one step, then back.
  auto place_b = [&](double x) {
    s.grains.x[1] = x;
    s.elements.wx[1] = x;
  };
  const double x_b = s.grains.x[1];
  place_b(x_b + 5e-5);
  step_once(s);
  ASSERT_FALSE(s.pairs.empty());
  EXPECT_EQ(s.grains.torque[1], 0.0) << "apart: no moment";
  place_b(x_b);
  const double w_rel = s.grains.omega[1] - s.grains.omega[0];
  step_once(s);
  EXPECT_NEAR(-s.grains.torque[1], kr * w_rel * kDt, 1e-12 * m_before) << "the moment before the gap was " << m_before;
}

TEST(RollingResistance, RefusedWithoutALawBeforeIt) {
  const std::string text = R"(
[scene]
density = 2000.0
dt = 1e-6
steps = 1
[[grain]]
elements = [[0.0, 0.0, 0.001]]
[[engine]]
type = "rolling_resistance"
mu_r = 0.1
[[engine]]
type = "leapfrog"
)";
  try {
    test::load(text);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("law listed before it"), std::string::npos) << e.what();
  }
}

// The pair of spinning_pair, stepped once (the law marks the contact touching), with a moment spring
// of kr_factor (none when 0).
LoadedScene blocked_pair(double kr_factor) {
  std::string text = R"(
[scene]
density = 2000.0
dt = 1e-9
steps = 1
allow_initial_overlap = true
[[grain]]
elements = [[0.0, 0.0, 0.001]]
blocked = "xy"
[[grain]]
elements = [[0.00198, 0.0, 0.001]]
blocked = "xy"
[[engine]]
type = "verlet_collider"
[[engine]]
type = "linear_spring"
kn = 1e6
ks = 5e5
mu = 0.5
)";
  if (kr_factor > 0.0) text += "[[engine]]\ntype = \"rolling_resistance\"\nmu_r = 10.0\nkr_factor = " + test::num(kr_factor) + "\n";
  text += "[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene ls = test::load(text);
  setup_engines(ls.scene);
  step_once(ls.scene);
  return ls;
}

TEST(RollingResistance, CriticalTimestepCountsTheMomentSpring) {
  const double r = 0.001, reff = 0.5 * r, kr_factor = 1e4;
  LoadedScene plain = blocked_pair(0.0), stiff = blocked_pair(kr_factor);
  const double inertia = 1.0 / plain.scene.grains.inv_inertia[0];  // kg m, a disc: m r^2 / 2
  const double kr = kr_factor * kKs * reff * reff;
  const double arm = 0.5 * 0.00198;  // m, centroid to the contact point (the middle of the overlap)
  const double tangential = 2.0 * kKs * arm * arm / inertia, moment = 2.0 * kr / inertia;  // 1/s^2
  const double dt_plain = critical_timestep(plain.scene, 0.0), dt_stiff = critical_timestep(stiff.scene, 0.0);
  // Without a moment spring the bound is the tangential spring's, as before.
  EXPECT_NEAR(dt_plain, 2.0 / std::sqrt(tangential), 1e-12 * dt_plain);
  EXPECT_NEAR(dt_stiff, 2.0 / std::sqrt(tangential + moment), 1e-12 * dt_stiff);
  // The moment spring's own mode (the two discs counter-rotating) is 2 kr / I: dt must resolve it.
  EXPECT_LT(dt_stiff, 2.0 / std::sqrt(moment)) << "dt_crit " << dt_stiff << " s ignores the moment spring";
  std::printf("dt_crit without the moment spring %.4g s, with kr_factor 1e4 %.4g s\n", dt_plain, dt_stiff);
}

}  // namespace
}  // namespace clump2d
