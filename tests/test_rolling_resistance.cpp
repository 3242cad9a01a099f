// Analytic checks of rolling_resistance (plugin/rolling_resistance.*): on two discs held at a fixed
// overlap (translation blocked), one spinning, the moment grows on its spring by kr w dt per step
// (kr = ks R^2) until the cap mu_r R Fn and stays there, as a pure couple (the torques cancel, the
// forces are the law's); the energy ledger books the spring and the slip. The trajectory-level
// comparison with LIGGGHTS' rolling_friction epsd2 is LiggghtsParticles.RollingResistance*.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/engine.hpp"
#include "core/input_error.hpp"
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

}  // namespace
}  // namespace clump2d
