// order_grains_spatially (core/spatial_order.hpp): renumbering grains in band order of their
// centroids (row-major bands one grain spacing high) is the same mechanical state under other ids. Checked on a dense tiled biaxial state
// (contacts with tangential history across the tiling's copy boundaries, pairs turned round):
// every grain keeps its mass, position and elements, the pair list stays sorted with a < b, each
// grain then feels the force and torque of the grain it was (the sums run in another order:
// agreement to round-off), and neighbours are closer in index than before (the point of it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <vector>

#include "bench/prepared_state.hpp"
#include "core/input_error.hpp"
#include "protocols/observables.hpp"
#include "core/spatial_order.hpp"
#include "core/state_io.hpp"
#include "engine_test_util.hpp"
#include "run/runner.hpp"

using namespace clump2d;

namespace {

TEST(SpatialOrder, BandsAreOneGrainSpacingHigh) {
  EXPECT_EQ(spatial_band_count(400, 1.0, 1.0), 20);    // spacing 0.05 m
  EXPECT_EQ(spatial_band_count(400, 4.0, 1.0), 10);    // spacing 0.1 m
  EXPECT_EQ(spatial_band_count(64000, 8.0, 8.0), 253);  // sqrt(64000)
  EXPECT_EQ(spatial_band_count(3, 1.0, 1e-3), 1);      // at least one
  EXPECT_EQ(spatial_band_count(0, 1.0, 1.0), 1);
  EXPECT_EQ(spatial_band_count(10, 0.0, 1.0), 1);      // degenerate extent (one column of grains)
}

// (band, u) of grain g, as order_grains_spatially computes it for a periodic cell.
std::pair<int, double> band_key(const Scene& s, std::size_t g) {
  const Mat2 hinv = s.cell.h.inverse();
  const Vec2 r = hinv * Vec2{s.grains.x[g], s.grains.y[g]};
  const double area = std::fabs(s.cell.h.det());
  const double height = area / std::hypot(s.cell.h.xx, s.cell.h.yx);
  const int bands = spatial_band_count(s.grains.size(), area / height, height);
  return {std::min(bands - 1, static_cast<int>((r.y - std::floor(r.y)) * bands)), r.x - std::floor(r.x)};
}

// The tiled 2 x 2 bench state, optionally renumbered before the engines' setup (as shear_scene).
LoadedScene tiled_state(const BenchCase& c, const std::filesystem::path& state, bool spatial, std::vector<int>* order) {
  LoadedScene loaded = read_scene_text(shear_scene_toml(c, 2.0, 1000), "<spatial order test>", CLUMP2D_SOURCE_DIR);
  load_state_file(loaded.scene, state, false);
  tile_periodic(loaded.scene, 2);
  if (spatial) *order = order_grains_spatially(loaded.scene);
  setup_engines(loaded.scene);
  return loaded;
}

// The 90th percentile of |grain(b) - grain(a)| over the touching pairs.
double index_distance_p90(const Scene& s) {
  std::vector<int> d;
  for (const ElementPair& p : s.pairs)
    if (p.touching) d.push_back(std::abs(s.elements.grain[p.b] - s.elements.grain[p.a]));
  if (d.empty()) return 0.0;
  std::sort(d.begin(), d.end());
  return d[d.size() * 9 / 10];
}

TEST(SpatialOrder, RenumberedStateIsTheSameState) {
  const BenchCase c = test::small_bench_case();
  const std::filesystem::path cache = std::filesystem::path(CLUMP2D_BINARY_DIR) / "test_spatial_order_cache";
  const auto state = prepared_state(c, cache, [](const std::string&) {});
  std::vector<int> order;
  LoadedScene one = tiled_state(c, state, false, nullptr);
  LoadedScene two = tiled_state(c, state, true, &order);
  Scene& a = one.scene;
  Scene& b = two.scene;
  const std::size_t G = a.grains.size();
  ASSERT_EQ(b.grains.size(), G);
  ASSERT_EQ(order.size(), G);
  ASSERT_EQ(b.elements.size(), a.elements.size());
  ASSERT_EQ(b.pairs.size(), a.pairs.size());

  // A permutation, in band order of the centroids, with each grain's own elements.
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < G; ++i) ASSERT_EQ(sorted[i], static_cast<int>(i));
  std::pair<int, double> last_key{-1, 0.0};
  int next_element = 0;
  for (std::size_t i = 0; i < G; ++i) {
    const std::size_t g = static_cast<std::size_t>(order[i]);
    EXPECT_EQ(b.grains.mass[i], a.grains.mass[g]);
    EXPECT_EQ(b.grains.inertia[i], a.grains.inertia[g]);
    EXPECT_EQ(b.grains.theta[i], a.grains.theta[g]);
    EXPECT_EQ(b.grains.element_count[i], a.grains.element_count[g]);
    EXPECT_EQ(b.grains.first_element[i], next_element);
    next_element += b.grains.element_count[i];
    for (int k = 0; k < b.grains.element_count[i]; ++k) {
      const int eb = b.grains.first_element[i] + k, ea = a.grains.first_element[g] + k;
      EXPECT_EQ(b.elements.grain[eb], static_cast<int>(i));
      EXPECT_EQ(b.elements.radius[eb], a.elements.radius[ea]);
      EXPECT_EQ(b.elements.ox[eb], a.elements.ox[ea]);
    }
    // Bands bottom to top, x within a band (the collider's wrap at setup moved grains by whole
    // cell vectors only: the same reduced coordinates modulo 1).
    const std::pair<int, double> key = band_key(b, i);
    EXPECT_GE(key, last_key) << "grain " << i;
    last_key = key;
  }
  // The collider's order after its rebuild at setup (scene.hpp): the touching pairs first, then
  // the others, each part by (a, b), and a < b in every pair.
  std::size_t touching_end = 0;
  while (touching_end < b.pairs.size() && b.pairs[touching_end].touching) ++touching_end;
  ASSERT_GT(touching_end, 0u);
  for (std::size_t k = 0; k < b.pairs.size(); ++k) {
    const ElementPair& q = b.pairs[k];
    ASSERT_LT(q.a, q.b);
    ASSERT_EQ(q.touching != 0, k < touching_end) << "pair " << k;
    if (k > 0 && k != touching_end) {
      ASSERT_TRUE(pair_order_less(b.pairs[k - 1], q)) << "pair " << k;
    }
  }
  // Neighbours near in index: in the 2 x 2 tiling of a randomly numbered 100-grain assembly,
  // touching grains are anywhere in their copy's G/4 (90th percentile of the index distance 97 of
  // 400 grains); in bands (20 bands of 20 grains here) 90 % lie within the next band (30). A
  // Morton order fails this: its tail reaches G/2.
  const double before = index_distance_p90(a), after = index_distance_p90(b);
  EXPECT_GT(before, 0.2 * static_cast<double>(G)) << "the test needs a state numbered far from spatially; after: " << after;
  EXPECT_LT(after, 0.1 * static_cast<double>(G)) << "90th percentile of |grain(b) - grain(a)| over touching pairs: " << before << " -> " << after;

  // Same dynamics: forces, torques and the Love stress agree to round-off after 1 and 51 steps.
  std::size_t touching_a = 0, touching_b = 0;
  for (int round = 0; round < 2; ++round) {
    advance(a, round == 0 ? 1 : 50);
    advance(b, round == 0 ? 1 : 50);
    double fmax = 0.0, dmax = 0.0, tmax = 0.0, dtorque = 0.0;
    for (std::size_t i = 0; i < G; ++i) {
      const std::size_t g = static_cast<std::size_t>(order[i]);
      fmax = std::max(fmax, std::hypot(a.grains.fx[g], a.grains.fy[g]));
      tmax = std::max(tmax, std::fabs(a.grains.torque[g]));
      dmax = std::max(dmax, std::hypot(b.grains.fx[i] - a.grains.fx[g], b.grains.fy[i] - a.grains.fy[g]));
      dtorque = std::max(dtorque, std::fabs(b.grains.torque[i] - a.grains.torque[g]));
    }
    ASSERT_GT(fmax, 0.0);
    EXPECT_LT(dmax, 1e-6 * fmax) << "after " << a.step << " steps";
    EXPECT_LT(dtorque, 1e-6 * tmax) << "after " << a.step << " steps";
    std::vector<long long> scratch;
    const Observation oa = observe(a, scratch), ob = observe(b, scratch);
    EXPECT_NEAR(ob.sxx, oa.sxx, 1e-6 * std::fabs(oa.sxx));
    EXPECT_NEAR(ob.syy, oa.syy, 1e-6 * std::fabs(oa.syy));
    touching_a = touching_b = 0;
    for (const ElementPair& p : a.pairs) touching_a += p.touching ? 1 : 0;
    for (const ElementPair& p : b.pairs) touching_b += p.touching ? 1 : 0;
    EXPECT_EQ(touching_b, touching_a);
  }
  EXPECT_GT(touching_a, G);  // dense: more contacts than grains, so the comparison means something
}

TEST(SpatialOrder, SceneKeyRenumbersAGeneratedAssembly) {
  const std::string base =
      "[scene]\nsteps = 10\nseed = 3\ndensity = 2000.0\n{ORDER}"
      "[assembly]\nseries = \"round\"\ncount = 60\nsolid_fraction = 0.4\nseed = 3\nfidelity = 0.05\nmin_radius = 0.1\n"
      "[cell]\nperiodic = true\n"
      "[[engine]]\ntype = \"verlet_collider\"\n"
      "[[engine]]\ntype = \"linear_spring\"\nkn = 1e8\nks = 1e8\nmu = 0.5\n"
      "[[engine]]\ntype = \"leapfrog\"\n[[engine]]\ntype = \"critical_timestep\"\n";
  auto with = [&](const std::string& order) {
    std::string t = base;
    t.replace(t.find("{ORDER}"), 7, order);
    return t;
  };
  LoadedScene given = test::load(with(""));
  LoadedScene spatial = test::load(with("grain_order = \"spatial\"\n"));
  const Scene &a = given.scene, &b = spatial.scene;
  ASSERT_EQ(a.grains.size(), b.grains.size());
  // The same grains (the same multiset of centroids), in band order.
  std::vector<std::pair<double, double>> ca, cb;
  for (std::size_t g = 0; g < a.grains.size(); ++g) ca.emplace_back(a.grains.x[g], a.grains.y[g]);
  for (std::size_t g = 0; g < b.grains.size(); ++g) cb.emplace_back(b.grains.x[g], b.grains.y[g]);
  EXPECT_NE(ca, cb);  // a generated assembly is not numbered in band order by chance
  std::sort(ca.begin(), ca.end());
  std::sort(cb.begin(), cb.end());
  EXPECT_EQ(ca, cb);
  std::pair<int, double> last{-1, 0.0};
  for (std::size_t g = 0; g < b.grains.size(); ++g) {
    const std::pair<int, double> key = band_key(b, g);
    EXPECT_GE(key, last);
    last = key;
    // Element world positions follow the renumbered grains.
    const int e = b.grains.first_element[g];
    EXPECT_EQ(b.elements.grain[e], static_cast<int>(g));
  }

  // A state loaded with --from takes the scene's order too: the state of the as-given run, run
  // again from a scene that asks for the spatial order, ends in band order with the same grains.
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(CLUMP2D_BINARY_DIR) / "test_spatial_order_from";
  fs::remove_all(dir);
  fs::create_directories(dir);
  setup_engines(given.scene);
  save_state_file(given.scene, dir / "given.state");
  LoadedScene rerun = test::load(with("grain_order = \"spatial\"\n"));
  RunOptions opt;
  opt.out_dir = dir / "run";
  opt.quiet = true;
  opt.from_state = dir / "given.state";
  ASSERT_EQ(run_scene(rerun, opt).exit_code, 0);
  Scene& r = rerun.scene;
  ASSERT_EQ(r.grains.size(), a.grains.size());
  std::vector<double> ma(a.grains.mass), mr(r.grains.mass);
  EXPECT_NE(ma, mr);  // renumbered (the masses of a generated assembly differ grain to grain)
  std::sort(ma.begin(), ma.end());
  std::sort(mr.begin(), mr.end());
  EXPECT_EQ(ma, mr);
  // Ten steps from the state: the grains have moved far less than a band, so the order holds.
  last = {-1, 0.0};
  int out_of_order = 0;
  for (std::size_t g = 0; g < r.grains.size(); ++g) {
    const std::pair<int, double> key = band_key(r, g);
    out_of_order += key < last ? 1 : 0;
    last = key;
  }
  EXPECT_EQ(out_of_order, 0);

  try {
    test::load(with("grain_order = \"hilbert\"\n"));
    FAIL() << "an unknown grain_order must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.grain_order"), std::string::npos) << e.what();
  }
}

}  // namespace
