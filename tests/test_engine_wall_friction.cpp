// The friction a protocol stage sets reaches the element pairs alone; element-wall contacts keep
// the law's wall_mu (plugin/coulomb_friction.hpp, docs/scene-format.md "Friction"), in every law:
// the semantics of the LIGGGHTS twin input (grain-grain coefficientFriction = the stage's, grain-
// wall = wall_mu), so that a wall-box preparation is the same test natively and in the twin.
// Checked in a wall box compacted at compact_mu = 0 with wall_mu = 0.3: while the compaction runs,
// no element pair carries a tangential force, the walls do (the grains slide along them), within
// their Coulomb limit wall_mu |Fn|, and each law's slip limit says the same.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/contact_model.hpp"
#include "core/engine.hpp"
#include "protocols/protocol.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

using namespace clump2d;

namespace {

constexpr double kWallMu = 0.3;

// 36 clumped grains from the library in a box of four walls the protocol places around them,
// compacted with compact_mu = 0 (the law's mu is 0.5) and no step cap reached within the test.
std::string wall_box(const std::string& law) {
  return "[scene]\nseed = 3\ndensity = 2000.0\nsteps = 1000000\n"
         "[assembly]\nseries = \"medium\"\ncount = 36\nsizing = \"native\"\nsolid_fraction = 0.5\naspect = 1.2\n"
         "fidelity = 0.08\nmin_radius = 0.12\nmax_circles = 4\nboundary = \"walls\"\nseed = 3\n"
         "[[engine]]\ntype = \"verlet_collider\"\n"
         "[[engine]]\n" + law + "mu = 0.5\nwall_mu = 0.3\n"
         "[[engine]]\ntype = \"biaxial_protocol\"\nboundary = \"walls\"\ncompact_rate = 20.0\ncompact_p = 2e5\n"
         "compact_mu = 0.0\n"
         "[[engine]]\ntype = \"global_damping\"\nalpha = 5.0\n"
         "[[engine]]\ntype = \"leapfrog\"\n"
         "[[engine]]\ntype = \"critical_timestep\"\nsafety = 0.5\n";
}

struct Observed {
  double max_pair_shear = 0.0;  // N/m
  double max_wall_shear = 0.0;  // N/m
  double max_wall_excess = 0.0; // largest |Fs| - wall_mu |Fn| over the wall contacts, N/m
  int wall_contacts = 0;        // contact-steps
  int steps = 0;                // compaction steps observed
  double pair_limit = -1.0, wall_limit = -1.0;  // the law's slip limits at the 100th, for |Fn| = 1 N/m
};

// Steps the scene while it compacts (at most max_steps) and records the contacts after each step.
Observed compact(const std::string& law, long long max_steps) {
  LoadedScene ls = read_scene_text(wall_box(law), "<wall friction " + law + ">", ".");
  Scene& s = ls.scene;
  setup_engines(s);
  const auto& contact_law = dynamic_cast<const ContactModel&>(*s.engines[1]);
  Observed o;
  for (long long i = 0; i < max_steps; ++i) {
    advance(s, 1);
    if (current_stage(s).name != "compact") break;
    ++o.steps;
    // The slip limits the outputs read (contact network, VTK friction_limit), per unit normal force,
    // mid-compaction (at its last step the protocol has already set the next stage's friction).
    if (o.steps == 100) {
      o.pair_limit = contact_law.slip_limit(s, 1.0, false);
      o.wall_limit = contact_law.slip_limit(s, 1.0, true);
    }
    for (const ElementPair& p : s.pairs) o.max_pair_shear = std::max(o.max_pair_shear, std::fabs(p.shear_force));
    for (const WallPair& p : s.wall_pairs) {
      if (!p.touching) continue;
      ++o.wall_contacts;
      o.max_wall_shear = std::max(o.max_wall_shear, std::fabs(p.shear_force));
      o.max_wall_excess = std::max(o.max_wall_excess, std::fabs(p.shear_force) - kWallMu * std::fabs(p.normal_force));
    }
  }
  return o;
}

void expect_walls_keep_wall_mu(const std::string& law) {
  const Observed o = compact(law, 20000);
  EXPECT_GT(o.steps, 200) << law;
  EXPECT_EQ(o.pair_limit, 0.0) << law;
  EXPECT_EQ(o.wall_limit, kWallMu) << law;
  EXPECT_EQ(o.max_pair_shear, 0.0) << law << ": compact_mu = 0 leaves the element pairs frictionless";
  EXPECT_GT(o.wall_contacts, 100) << law << ": the compaction pressed grains on the walls";
  EXPECT_GT(o.max_wall_shear, 0.0) << law << ": the walls kept wall_mu = 0.3 under compact_mu = 0";
  EXPECT_LE(o.max_wall_excess, 1e-9) << law << ": a wall contact above wall_mu |Fn|";
}

}  // namespace

TEST(WallFriction, LinearSpringWallsKeepWallMuUnderAStageOverride) {
  expect_walls_keep_wall_mu("type = \"linear_spring\"\nkn = 2.45e8\nks = 1.2e8\n");
}
TEST(WallFriction, YadeCundallStrackWallsKeepWallMuUnderAStageOverride) {
  expect_walls_keep_wall_mu("type = \"yade_cundall_strack\"\nkn = 2.45e8\nks = 1.2e8\n");
}
TEST(WallFriction, HertzMindlinWallsKeepWallMuUnderAStageOverride) {
  expect_walls_keep_wall_mu("type = \"hertz_mindlin\"\nyoung = 1e9\npoisson = 0.3\n");
}
TEST(WallFriction, LiggghtsHookeStiffnessWallsKeepWallMuUnderAStageOverride) {
  expect_walls_keep_wall_mu("type = \"liggghts_hooke_stiffness\"\nkn = 2.45e8\nkt = 1.2e8\ngamma_n = 50.0\n");
}
TEST(WallFriction, LiggghtsHertzWallsKeepWallMuUnderAStageOverride) {
  expect_walls_keep_wall_mu("type = \"liggghts_hertz\"\nyoung = 1e9\npoisson = 0.3\nrestitution = 0.8\n");
}
