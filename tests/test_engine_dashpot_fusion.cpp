// contact_dashpot fused into linear_spring's pass (contact_dashpot.hpp, "Fusion"): the same
// dashpot forces, energy and servo terms as the dashpot's own pass, to round-off. Checked on a
// dense prepared biaxial state (1.4 touching pairs per grain, shear stage, paper damping) run with
// `fuse = true` (the default) and `fuse = false`: after one step the grain forces, torques, Love
// stress, dashpot dissipation and viscous servo sums agree to 1e-12 of their size (the spring and
// dashpot forces of a pair are added before they reach the grains: another order of additions);
// after 200 steps the states still agree to 1e-6 (round-off amplified by the dynamics).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "protocols/observables.hpp"
#include "core/state_io.hpp"
#include "engine_test_util.hpp"
#include "plugin/contact_dashpot.hpp"

using namespace clump2d;

namespace {

LoadedScene shear_state(const BenchCase& c, const std::filesystem::path& state, bool fuse) {
  std::string text = shear_scene_toml(c, 2.0, 1000);
  const std::string dashpot = "type = \"contact_dashpot\"\n";
  const std::size_t at = text.find(dashpot);
  EXPECT_NE(at, std::string::npos) << "the bench pipeline lists no contact_dashpot";
  if (!fuse && at != std::string::npos) text.insert(at + dashpot.size(), "fuse = false\n");
  LoadedScene loaded = read_scene_text(text, "<dashpot fusion test>", CLUMP2D_SOURCE_DIR);
  load_state_file(loaded.scene, state, false);
  setup_engines(loaded.scene);
  return loaded;
}

const ContactDashpot* dashpot_of(const Scene& s) {
  for (const auto& e : s.engines)
    if (const auto* d = dynamic_cast<const ContactDashpot*>(e.get())) return d;
  return nullptr;
}

TEST(DashpotFusion, FusedPassGivesTheSeparatePassForces) {
  const BenchCase c = test::small_bench_case();
  ASSERT_EQ(c.damping, "paper");  // global damping + contact dashpots 0.01
  const std::filesystem::path cache = std::filesystem::path(CLUMP2D_BINARY_DIR) / "test_dashpot_fusion_cache";
  const auto state = prepared_state(c, cache, [](const std::string&) {});
  LoadedScene fused_run = shear_state(c, state, true), separate_run = shear_state(c, state, false);
  Scene& a = fused_run.scene;
  Scene& b = separate_run.scene;
  ASSERT_NE(dashpot_of(a), nullptr);
  EXPECT_TRUE(dashpot_of(a)->fused());
  EXPECT_FALSE(dashpot_of(b)->fused());

  for (const long long steps : {1LL, 199LL}) {
    advance(a, steps);
    advance(b, steps);
    const double tol = a.step == 1 ? 1e-12 : 1e-6;
    double fmax = 0.0, tmax = 0.0, df = 0.0, dtq = 0.0;
    for (std::size_t g = 0; g < a.grains.size(); ++g) {
      fmax = std::max(fmax, std::hypot(b.grains.fx[g], b.grains.fy[g]));
      tmax = std::max(tmax, std::fabs(b.grains.torque[g]));
      df = std::max(df, std::hypot(a.grains.fx[g] - b.grains.fx[g], a.grains.fy[g] - b.grains.fy[g]));
      dtq = std::max(dtq, std::fabs(a.grains.torque[g] - b.grains.torque[g]));
    }
    ASSERT_GT(fmax, 0.0);
    EXPECT_LT(df, tol * fmax) << "after " << a.step << " steps";
    EXPECT_LT(dtq, tol * tmax) << "after " << a.step << " steps";
    // The dashpots did work, and the same work in both.
    ASSERT_GT(b.energy.dashpot_dissipation, 0.0);
    EXPECT_NEAR(a.energy.dashpot_dissipation, b.energy.dashpot_dissipation, tol * b.energy.dashpot_dissipation);
    ASSERT_GT(b.axis_viscosity_sum.x, 0.0);
    EXPECT_NEAR(a.axis_viscosity_sum.x, b.axis_viscosity_sum.x, tol * b.axis_viscosity_sum.x);
    EXPECT_NEAR(a.axis_viscosity_sum.y, b.axis_viscosity_sum.y, tol * b.axis_viscosity_sum.y);
    std::vector<long long> scratch;
    const Observation oa = observe(a, scratch), ob = observe(b, scratch);
    EXPECT_NEAR(oa.sxx, ob.sxx, tol * std::fabs(ob.sxx));
    EXPECT_NEAR(oa.syy, ob.syy, tol * std::fabs(ob.syy));
  }
}

TEST(DashpotFusion, NotFusedWhenAnEngineStandsBetween) {
  // global_damping between the law and the dashpot: the dashpot keeps its own pass.
  const std::string text =
      "[scene]\nsteps = 10\ndt = 1e-6\nallow_initial_overlap = true\n"
      "[[grain]]\nelements = [[0.0, 0.0, 0.01]]\nvelocity = [1.0, 0.0]\n"
      "[[grain]]\nelements = [[0.0199, 0.0, 0.01]]\n"
      "[[engine]]\ntype = \"verlet_collider\"\n"
      "[[engine]]\ntype = \"linear_spring\"\nkn = 1e7\nks = 1e7\nmu = 0.5\n"
      "[[engine]]\ntype = \"global_damping\"\nalpha = 1.0\n"
      "[[engine]]\ntype = \"contact_dashpot\"\nzeta_n = 0.1\nzeta_t = 0.1\n"
      "[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(text);
  setup_engines(l.scene);
  ASSERT_NE(dashpot_of(l.scene), nullptr);
  EXPECT_FALSE(dashpot_of(l.scene)->fused());
  advance(l.scene, 10);
  EXPECT_GT(l.scene.energy.dashpot_dissipation, 0.0);  // it still damps, in its own pass
}

}  // namespace
