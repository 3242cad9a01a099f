// tile_periodic (bench/prepared_state.*): the n x n tiling of a prepared periodic state
// is the same state in a larger cell: every copy of a grain feels the same force and torque, the
// Love stress and the contact statistics per grain are unchanged, and stepping both keeps them equal.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "bench/prepared_state.hpp"
#include "protocols/observables.hpp"
#include "engine_test_util.hpp"
#include "run/runner.hpp"

using namespace clump2d;

namespace {

std::size_t touching(const Scene& s) {
  std::size_t n = 0;
  for (const ElementPair& p : s.pairs) n += p.touching ? 1 : 0;
  return n;
}

TEST(BiaxialTiling, TiledStateIsTheSameStateInALargerCell) {
  const BenchCase c = test::small_bench_case();
  const std::filesystem::path cache = std::filesystem::path(CLUMP2D_BINARY_DIR) / "test_biaxial_tiling_cache";
  const auto state = prepared_state(c, cache, [](const std::string&) {});
  LoadedScene one = shear_scene(c, state, 1);
  LoadedScene two = shear_scene(c, state, 2);
  Scene& a = one.scene;
  Scene& b = two.scene;
  ASSERT_EQ(b.grains.size(), 4 * a.grains.size());
  ASSERT_EQ(b.elements.size(), 4 * a.elements.size());
  EXPECT_EQ(b.pairs.size(), 4 * a.pairs.size());
  EXPECT_DOUBLE_EQ(b.dt, a.dt);  // same contacts per grain -> same critical timestep
  for (int k = 0; k < 3; ++k) {
    advance(a, k == 0 ? 1 : 50);
    advance(b, k == 0 ? 1 : 50);
    EXPECT_EQ(touching(b), 4 * touching(a));
    ASSERT_GT(touching(a), a.grains.size());  // dense: more contacts than grains
    std::vector<long long> scratch;
    const Observation oa = observe(a, scratch), ob = observe(b, scratch);
    EXPECT_NEAR(ob.sxx, oa.sxx, 1e-6 * std::fabs(oa.sxx));
    EXPECT_NEAR(ob.syy, oa.syy, 1e-6 * std::fabs(oa.syy));
    EXPECT_NEAR(ob.coordination, oa.coordination, 1e-12);
    // Each copy of grain g moves like g (sums in another order: agreement to roundoff, growing
    // slowly with the steps as the dynamics amplify it).
    double fmax = 0.0, dmax = 0.0;
    const std::size_t G = a.grains.size();
    for (std::size_t g = 0; g < G; ++g) fmax = std::max(fmax, std::hypot(a.grains.fx[g], a.grains.fy[g]));
    for (std::size_t copy = 0; copy < 4; ++copy)
      for (std::size_t g = 0; g < G; ++g) {
        dmax = std::max(dmax, std::hypot(b.grains.fx[copy * G + g] - a.grains.fx[g], b.grains.fy[copy * G + g] - a.grains.fy[g]));
        EXPECT_NEAR(b.grains.theta[copy * G + g], a.grains.theta[g], 1e-9);
      }
    EXPECT_LT(dmax, 1e-6 * fmax) << "after " << a.step << " steps";
  }
}

}  // namespace
