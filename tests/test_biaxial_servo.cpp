// The servo on small assemblies of clumps: consolidation reaches sigma0 within its tolerance on
// both axes, then the lateral stress stays within 1 % of sigma0 at every step of shear (periodic
// cell). For a wall box the same protocol consolidates on the wall stresses; the wall force is
// carried by few contacts and jumps when one forms or breaks, so the bound is looser there.
// Stresses are taken from the core's observables (observe()), not from the protocol's own measure.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "protocols/observables.hpp"
#include "protocols/biaxial_protocol.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

using namespace clump2d;
namespace fs = std::filesystem;

namespace {

std::string case_text(const char* name) {
  std::ifstream in(fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "biaxial" / name);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void replace(std::string& t, const std::string& a, const std::string& b) {
  const auto at = t.find(a);
  ASSERT_NE(at, std::string::npos) << a;
  t.replace(at, a.size(), b);
}

BiaxialProtocol* protocol(Scene& s) {
  for (auto& e : s.engines)
    if (auto* p = dynamic_cast<BiaxialProtocol*>(e.get())) return p;
  return nullptr;
}

constexpr double kSigma0 = 1e6;  // Pa, as in the case files

}  // namespace

TEST(BiaxialServo, PeriodicConsolidationAndShearHoldSigma0) {
  std::string t = case_text("small_mu05.toml");
  replace(t, "shear_strain = 0.2", "shear_strain = 0.05");
  LoadedScene ls = read_scene_text(t, "<servo>", fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "biaxial");
  Scene& s = ls.scene;
  setup_engines(s);
  BiaxialProtocol* p = protocol(s);
  ASSERT_NE(p, nullptr);
  std::vector<long long> scratch;
  bool consolidated = false;
  double worst = 0.0;
  long long shear_steps = 0;
  while (!s.stop_requested && s.step < s.max_steps) {
    const int before = current_stage(s).index;
    advance(s, 1);
    if (before == BiaxialProtocol::Consolidate && current_stage(s).index == BiaxialProtocol::Shear) {
      // The step that ended consolidation: its forces are still in the scene.
      const Observation o = observe(s, scratch);
      EXPECT_NEAR(o.sxx / kSigma0, 1.0, 0.01);
      EXPECT_NEAR(o.syy / kSigma0, 1.0, 0.01);
      EXPECT_LT(o.unbalanced, 0.02);
      consolidated = true;
    } else if (current_stage(s).index == BiaxialProtocol::Shear) {
      const Observation o = observe(s, scratch);
      worst = std::max(worst, std::fabs(o.sxx / kSigma0 - 1.0));
      ++shear_steps;
    }
  }
  ASSERT_TRUE(consolidated);
  EXPECT_GT(shear_steps, 1000);
  std::printf("periodic: max |sxx/sigma0 - 1| over %lld shear steps = %.4f %%\n", shear_steps, 100 * worst);
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(p->servo_max_error(), worst, 0.002);  // the protocol's own record agrees
}

TEST(BiaxialServo, WallBoxConsolidatesOnWallStress) {
  std::string t = case_text("small_mu05.toml");
  replace(t, "seed = 2\n\n[cell]\nperiodic = true\n", "seed = 2\nboundary = \"walls\"\n");
  replace(t, "count = 120", "count = 80");
  replace(t, "mu = 0.5\n", "mu = 0.5\nwall_mu = 0.0\n");
  replace(t, "type = \"biaxial_protocol\"\n", "type = \"biaxial_protocol\"\nboundary = \"walls\"\n");
  replace(t, "shear_strain = 0.2", "shear_strain = 0.02");
  LoadedScene ls = read_scene_text(t, "<servo-walls>", fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "biaxial");
  Scene& s = ls.scene;
  setup_engines(s);  // places the four walls around the grains
  ASSERT_EQ(s.walls.size(), 4u);
  std::vector<long long> scratch;
  bool consolidated = false;
  double worst = 0.0, sum = 0.0;
  long long n = 0;
  while (!s.stop_requested && s.step < s.max_steps) {
    const int before = current_stage(s).index;
    advance(s, 1);
    const Observation o = observe(s, scratch);
    // Both lateral walls: (left + right) / 2 per unit height, as the servo reads it.
    const double sxx_wall = 0.5 * (-dot(s.walls[0].force, s.walls[0].normal) - dot(s.walls[1].force, s.walls[1].normal)) / o.height;
    const double syy_wall = 0.5 * (-dot(s.walls[2].force, s.walls[2].normal) - dot(s.walls[3].force, s.walls[3].normal)) / o.width;
    if (before == BiaxialProtocol::Consolidate && current_stage(s).index == BiaxialProtocol::Shear) {
      EXPECT_NEAR(sxx_wall / kSigma0, 1.0, 0.01);
      EXPECT_NEAR(syy_wall / kSigma0, 1.0, 0.01);
      // The Love stress of the box (wall contacts included) agrees with the wall stress to the
      // size effect of a box 8 grains wide.
      EXPECT_NEAR(o.sxx / kSigma0, 1.0, 0.1);
      EXPECT_NEAR(o.syy / kSigma0, 1.0, 0.1);
      consolidated = true;
    } else if (current_stage(s).index == BiaxialProtocol::Shear) {
      const double e = std::fabs(sxx_wall / kSigma0 - 1.0);
      worst = std::max(worst, e);
      sum += e;
      ++n;
    }
  }
  ASSERT_TRUE(consolidated);
  ASSERT_GT(n, 1000);
  std::printf("walls: max |sxx_wall/sigma0 - 1| = %.3f %%, mean %.4f %% over %lld shear steps\n", 100 * worst,
              100 * sum / static_cast<double>(n), n);
  EXPECT_LT(sum / static_cast<double>(n), 0.005);
  EXPECT_LT(worst, 0.05);
}

// The paper pipeline (contact dashpots zeta = 0.01, global damping) at a small safety factor
// (0.2): the stress the servo reads holds the dashpots' viscous part, which answers the rate the
// servo sets within the same step. Sized on the elastic stiffness alone, the servo's loop gain
// grew as 1/dt and the lateral rate alternated sign every step (found by the timestep ladder of
// `clump2d bench accuracy`: energy error -0.097, sigma_xx stuck at 0.990 sigma0 on 1000 grains at
// safety 0.25). With the viscous response in the servo's step (Scene::axis_viscosity_sum) the
// lateral stress holds and the ledger closes.
TEST(BiaxialServo, DashpotsAtSmallTimestepDoNotDriveTheServoUnstable) {
  std::string t = case_text("small_mu05.toml");
  replace(t, "shear_strain = 0.2", "shear_strain = 0.02");
  replace(t, "safety = 0.5", "safety = 0.2");
  replace(t, "[[engine]]\ntype = \"biaxial_protocol\"",
          "[[engine]]\ntype = \"contact_dashpot\"\nzeta_n = 0.01\nzeta_t = 0.01\n\n[[engine]]\ntype = \"biaxial_protocol\"");
  replace(t, "type = \"local_damping\"\nlambda = 0.3", "type = \"global_damping\"\nalpha = 5.0");
  LoadedScene ls = read_scene_text(t, "<servo-dashpot>", fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "biaxial");
  Scene& s = ls.scene;
  setup_engines(s);
  std::vector<long long> scratch;
  double worst = 0.0, sum = 0.0;
  long long shear_steps = 0;
  while (!s.stop_requested && s.step < s.max_steps) {
    advance(s, 1);
    if (current_stage(s).index != BiaxialProtocol::Shear) continue;
    const Observation o = observe(s, scratch);
    if (++shear_steps <= 200) continue;  // the first steps of the stage set the rate
    worst = std::max(worst, std::fabs(o.sxx / kSigma0 - 1.0));
    sum += std::fabs(o.sxx / kSigma0 - 1.0);
  }
  ASSERT_GT(shear_steps, 1000) << "the shear stage did not run";
  const EnergyLedger& e = s.energy;
  const double dissipated = e.friction_dissipation + e.viscous_dissipation + e.local_damping_dissipation + e.dashpot_dissipation;
  const double imbalance = e.initial + e.boundary_work + e.gravity_work - s.elastic_energy - s.kinetic_centred - dissipated;
  const double scale = std::fabs(e.boundary_work) + std::fabs(s.elastic_energy) + dissipated;
  std::printf("dashpots at safety 0.2: lateral error mean %.2e max %.2e over %lld shear steps; ledger %.2e (dashpot %.3g J/m)\n",
              sum / static_cast<double>(shear_steps - 200), worst, shear_steps, imbalance / scale, e.dashpot_dissipation);
  // Bounds: with the elastic-only step (checked by zeroing the viscous term) this case ran at a
  // mean lateral error of 1.2e-2, max 3.4e-2, and the ledger was off by 2.5e-2; with the viscous
  // response 3.9e-5, 5.6e-4 and 2.9e-5.
  EXPECT_LT(sum / static_cast<double>(shear_steps - 200), 2e-3);
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(std::fabs(imbalance / scale), 1e-3);
}
