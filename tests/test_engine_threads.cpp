// Determinism across thread counts (issue 9, with issue 8's threads): the same scene run on 1, 2
// and 3 threads must give bit-identical grains, contact histories and energy ledger. Every
// threaded loop writes disjoint data and leaves its sums to a fixed order (core/parallel.hpp,
// plugin/pair_loop.hpp); a loop that summed in thread order (an OpenMP `reduction(+)`, an atomic
// add into the grain forces) would fail here within a few hundred steps, because the round-off
// differences grow chaotically in a dense assembly.
//
// Each scene is large enough (400 clumps, ~3800 elements, > 2048 candidate pairs) for the threaded
// paths to run once the threshold is lowered to 2048 (below min_parallel_items() they run serially,
// which would make the test vacuous: it asserts the sizes), and goes through the stages that matter: a fast compaction into a jammed
// packing (300 1/s, jammed within the 2500 steps: the test asserts the contact count) with
// friction, dashpots, cohesion, both dampings and the protocol.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/parallel.hpp"
#include "engine_test_util.hpp"

namespace clump2d {
namespace {

// The threshold the threaded paths run above in these tests (the default, 65536, exceeds the scene).
constexpr std::size_t kTestParallelItems = 2048;

std::string scene_text(const std::string& law) {
  return "[scene]\nsteps = 1000000\nseed = 3\ndensity = 2000.0\n"
         "[assembly]\nseries = \"high\"\ncount = 400\nsolid_fraction = 0.6\nseed = 3\n"
         "[cell]\nperiodic = true\n"
         "[[engine]]\ntype = \"verlet_collider\"\n" +
         law +
         "[[engine]]\ntype = \"contact_dashpot\"\nzeta_n = 0.05\nzeta_t = 0.05\n"
         "[[engine]]\ntype = \"biaxial_protocol\"\ncompact_rate = 300.0\ncompact_p = 1e8\nsigma0 = 1e6\n"
         "shear_rate = 2.0\n"
         "[[engine]]\ntype = \"global_damping\"\nalpha = 5.0\n"
         "[[engine]]\ntype = \"local_damping\"\nlambda = 0.2\n"
         "[[engine]]\ntype = \"leapfrog\"\n"
         "[[engine]]\ntype = \"critical_timestep\"\nsafety = 0.5\ninterval = 500\n";
}

const char* kLinearSpring = "[[engine]]\ntype = \"linear_spring\"\nkn = 2.45e9\nks = 2.45e9\nmu = 0.5\ncohesion = 50.0\n";
const char* kYade = "[[engine]]\ntype = \"yade_cundall_strack\"\nkn = 2.45e9\nks = 1.0e9\nmu = 0.5\n";
const char* kLiggghts = "[[engine]]\ntype = \"liggghts_hooke_stiffness\"\nkn = 2.45e9\nkt = 1.0e9\nmu = 0.5\ngamma_n = 100.0\n";
// rolling_resistance runs in the law's pass (its moments are the contacts' couples, threaded with
// the law's kernel and added in pair order).
const char* kYadeRolling = "[[engine]]\ntype = \"yade_cundall_strack\"\nkn = 2.45e9\nks = 1.0e9\nmu = 0.5\n"
                           "[[engine]]\ntype = \"rolling_resistance\"\nmu_r = 0.1\nkr_factor = 0.5\n";

// Everything a run produces that later steps or outputs depend on, as raw bits.
struct Fingerprint {
  std::uint64_t grains = 0;
  std::vector<std::uint64_t> pairs;   // history of every candidate pair
  std::vector<std::uint64_t> ledger;  // energy ledger, stress virial, servo stiffness
  std::size_t pair_count = 0, element_count = 0, touching = 0;
  long long step = 0;
};

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

Fingerprint run(const std::string& law, int threads, long long steps) {
  set_step_threads(threads);
  set_min_parallel_items(kTestParallelItems);
  LoadedScene loaded = test::load(scene_text(law));
  Scene& s = loaded.scene;
  setup_engines(s);
  advance(s, steps);
  set_step_threads(1);
  Fingerprint f;
  f.grains = test::state_hash(s);
  for (const ElementPair& p : s.pairs)
    for (double v : {p.normal_force, p.shear_force}) f.pairs.push_back(bits(v));
  for (double v : s.pair_history) f.pairs.push_back(bits(v));
  const EnergyLedger& e = s.energy;
  for (double v : {e.boundary_work, e.gravity_work, e.friction_dissipation, e.viscous_dissipation,
                   e.local_damping_dissipation, e.dashpot_dissipation, e.initial, s.elastic_energy, s.kinetic_centred,
                   s.contact_virial.xx, s.contact_virial.xy, s.contact_virial.yx, s.contact_virial.yy,
                   s.axis_stiffness_sum.x, s.axis_stiffness_sum.y, s.cell.h.xx, s.cell.h.yy, s.dt})
    f.ledger.push_back(bits(v));
  f.pair_count = s.pairs.size();
  for (const ElementPair& p : s.pairs) f.touching += p.touching ? 1 : 0;
  f.element_count = s.elements.size();
  f.step = s.step;
  return f;
}

void expect_thread_independent(const std::string& law) {
  ASSERT_TRUE(openmp_available()) << "built without OpenMP: the threaded paths do not exist";
  const long long steps = 2500;
  const Fingerprint one = run(law, 1, steps);
  // The threaded paths only run above the size threshold: a smaller scene would test nothing.
  ASSERT_GE(one.pair_count, kTestParallelItems);
  ASSERT_GE(one.element_count, kTestParallelItems);
  // ... and a gas would exercise little: the fast compaction (300 1/s) jams the packing (~1800
  // touching pairs on ~3800 elements, 4+ contacts per grain).
  ASSERT_GE(one.touching, one.element_count / 3) << "too few contacts for a meaningful check";
  std::printf("%zu elements, %zu candidate pairs, %zu touching after %lld steps\n", one.element_count, one.pair_count,
              one.touching, one.step);
  for (int threads : {2, 3}) {
    const Fingerprint many = run(law, threads, steps);
    EXPECT_EQ(many.step, one.step);
    EXPECT_EQ(many.grains, one.grains) << threads << " threads: grain state differs";
    EXPECT_EQ(many.pairs, one.pairs) << threads << " threads: contact histories differ";
    EXPECT_EQ(many.ledger, one.ledger) << threads << " threads: energy ledger or virial differs";
  }
}

// The pair passes add in (a, b) order whatever the list's order (scene.hpp, pair orders;
// pair_loop.hpp): a run whose list is re-sorted into (a, b) order alone gives the same bits as one
// left in the collider's order (touching pairs first), on 1 and 2 threads. Before, the passes
// added in list order: with the touching-first list a resumed run, whose collider rebuilds at
// other steps, was no longer byte-identical (the CLI restart tests, a wall box, cover that case;
// here, in a periodic cell, a rebuild also wraps grains by cell vectors, which changes round-off
// by itself, so both runs keep the same rebuild steps).
std::vector<std::uint64_t> touching_fingerprint(const Scene& s, std::size_t& touching) {
  std::vector<std::uint64_t> out;
  touching = 0;
  const std::size_t stride = s.history_layout.stride();
  for_each_pair_index_in_order(s.pairs, first_pair_run_end(s.pairs), [&](std::size_t i) {
    const ElementPair& p = s.pairs[i];
    if (!p.touching) return;
    ++touching;
    out.push_back(pair_order_key(p.a, p.b));
    for (double v : {p.normal_force, p.shear_force}) out.push_back(bits(v));
    for (std::size_t k = 0; k < stride; ++k) out.push_back(bits(s.pair_history[i * stride + k]));
  });
  out.push_back(test::state_hash(s));
  for (double v : {s.energy.friction_dissipation, s.energy.dashpot_dissipation, s.energy.boundary_work, s.elastic_energy,
                   s.contact_virial.xx, s.contact_virial.xy, s.contact_virial.yy, s.axis_stiffness_sum.x})
    out.push_back(bits(v));
  return out;
}

TEST(EnginePairOrder, ListOrderChangesNoBit) {
  ASSERT_TRUE(openmp_available());
  for (int threads : {1, 2}) {
    set_step_threads(threads);
    set_min_parallel_items(kTestParallelItems);
    LoadedScene left = test::load(scene_text(kLinearSpring)), resorted = test::load(scene_text(kLinearSpring));
    Scene &a = left.scene, &b = resorted.scene;
    setup_engines(a);
    setup_engines(b);
    advance(a, 1500);
    advance(b, 1500);
    // The collider's list has its two parts, and pairs have started touching in the second since
    // the last rebuild (else the merge of the passes would not be exercised).
    const std::size_t split = first_pair_run_end(a.pairs);
    std::size_t tail_touching = 0;
    for (std::size_t i = split; i < a.pairs.size(); ++i) tail_touching += a.pairs[i].touching ? 1 : 0;
    ASSERT_LT(split, a.pairs.size()) << "the list is one ascending run: the test exercises nothing";
    ASSERT_GT(tail_touching, 0u) << "no contact formed since the last rebuild";
    sort_pairs(b);  // the list in plain (a, b) order, each history row with its pair
    advance(a, 500);
    advance(b, 500);
    set_step_threads(1);
    std::size_t touching_a = 0, touching_b = 0;
    const auto fa = touching_fingerprint(a, touching_a), fb = touching_fingerprint(b, touching_b);
    ASSERT_GT(touching_a, a.elements.size() / 3) << "too few contacts for a meaningful check";
    EXPECT_EQ(touching_a, touching_b);
    EXPECT_EQ(fa, fb) << threads << " threads: the list's order changed the run";
  }
}

TEST(EngineThreads, LinearSpringWithCohesionAndDampingIsThreadIndependent) { expect_thread_independent(kLinearSpring); }
TEST(EngineThreads, YadeCundallStrackIsThreadIndependent) { expect_thread_independent(kYade); }
TEST(EngineThreads, LiggghtsHookeStiffnessIsThreadIndependent) { expect_thread_independent(kLiggghts); }
TEST(EngineThreads, YadeCundallStrackWithRollingResistanceIsThreadIndependent) { expect_thread_independent(kYadeRolling); }

}  // namespace
}  // namespace clump2d
