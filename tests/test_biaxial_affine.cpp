// Affine check of the biaxial boundaries with no contacts: the imposed strain rate must move the
// periodic cell and the grains (or the walls) exactly as the discrete kinematics says, and the
// strain measures must be exact.
//
// Leapfrog applies x += (v + L x) dt and H += L H dt; with zero fluctuation velocities and no
// forces, one step is x <- (I + L dt) x and H <- (I + L dt) H, so after n steps
// H_n = (I + L dt)^n H_0 and every grain keeps its reduced coordinates s = H^-1 x. For the
// protocol's L = diag(-r, -r) each edge shrinks by the factor (1 - r dt)^n, the logarithmic strain
// is exactly -n ln(1 - r dt) and eps_v = (1 - r dt)^(2n) - 1. Tolerances are a few ulps of the
// accumulated round-off (n multiplications): 1e-12 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "core/engine.hpp"
#include "protocols/observables.hpp"
#include "protocols/biaxial_protocol.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

using namespace clump2d;

namespace {

// Three single-disc grains of radius 0.01 m far apart in a 1 m x 0.8 m cell (no contacts), one of
// them near the corner so that it leaves the cell and is wrapped during the run.
std::string scene_text(const std::string& boundary_block, const std::string& protocol) {
  std::ostringstream o;
  o.precision(17);
  o << "[scene]\nsteps = 100000\ndt = 1e-4\n" << boundary_block
    << "[[grain]]\nelements = [[0.2, 0.3, 0.01]]\n"
       "[[grain]]\nelements = [[0.7, 0.6, 0.01]]\n"
       "[[grain]]\nelements = [[0.985, 0.79, 0.01]]\n"
       "[[engine]]\ntype = \"verlet_collider\"\n"
       "[[engine]]\ntype = \"linear_spring\"\nkn = 1e8\nks = 1e8\nmu = 0.5\n"
    << protocol << "[[engine]]\ntype = \"leapfrog\"\n";
  return o.str();
}

}  // namespace

TEST(BiaxialAffine, CompactionMovesCellAndGrainsExactly) {
  const double r = 2.0;  // 1/s
  LoadedScene ls = read_scene_text(
      scene_text("[cell]\nperiodic = true\nsize = [1.0, 0.8]\n",
                 "[[engine]]\ntype = \"biaxial_protocol\"\ncompact_rate = 2.0\ncompact_steps = 1000000\n"),
      "<affine>", ".");
  Scene& s = ls.scene;
  setup_engines(s);
  const Mat2 h0 = s.cell.h;
  std::vector<Vec2> s0;
  const Mat2 hinv0 = h0.inverse();
  for (std::size_t g = 0; g < s.grains.size(); ++g) s0.push_back(hinv0 * Vec2{s.grains.x[g], s.grains.y[g]});
  const long long n = 3000;
  advance(s, n);
  EXPECT_EQ(current_stage(s).name, "compact");
  const double f = std::pow(1.0 - r * s.dt, static_cast<double>(n));
  EXPECT_NEAR(s.cell.h.xx, f * h0.xx, 1e-12 * h0.xx);
  EXPECT_NEAR(s.cell.h.yy, f * h0.yy, 1e-12 * h0.yy);
  EXPECT_EQ(s.cell.h.xy, 0.0);
  EXPECT_EQ(s.cell.h.yx, 0.0);
  // Grains keep their reduced coordinates (modulo a wrap by whole cells).
  const Mat2 hinv = s.cell.h.inverse();
  for (std::size_t g = 0; g < s.grains.size(); ++g) {
    const Vec2 red = hinv * Vec2{s.grains.x[g], s.grains.y[g]};
    const double dx = red.x - s0[g].x, dy = red.y - s0[g].y;
    EXPECT_NEAR(dx - std::round(dx), 0.0, 1e-12) << "grain " << g;
    EXPECT_NEAR(dy - std::round(dy), 0.0, 1e-12) << "grain " << g;
    EXPECT_EQ(s.grains.vx[g], 0.0);
    EXPECT_EQ(s.grains.vy[g], 0.0);
  }
  // Strain measures from the reference size taken at setup.
  std::vector<long long> scratch;
  const Observation o = observe(s, scratch);
  const double eps = -static_cast<double>(n) * std::log1p(-r * s.dt);
  EXPECT_NEAR(o.eps_xx, eps, 1e-12);
  EXPECT_NEAR(o.eps_yy, eps, 1e-12);
  EXPECT_NEAR(o.eps_a, eps, 1e-12);
  EXPECT_NEAR(o.eps_v, f * f - 1.0, 1e-12);
  EXPECT_EQ(s.pairs.size(), 0u);  // the test premise: no contacts
}

// A general velocity gradient (stretch, shear and spin) through the integrator alone: the cell
// follows H_n = (I + L dt)^n H_0 (computed here by repeated 2x2 products) and grains keep their
// reduced coordinates; the collider's wrap keeps them inside the deformed cell.
TEST(BiaxialAffine, GeneralVelocityGradientIsExact) {
  LoadedScene ls = read_scene_text(scene_text("[cell]\nperiodic = true\nsize = [1.0, 0.8]\n", ""), "<affine>", ".");
  Scene& s = ls.scene;
  setup_engines(s);
  const Mat2 l{-0.5, 0.3, 0.1, 0.4};  // 1/s
  s.cell.velocity_gradient = l;
  const Mat2 h0 = s.cell.h;
  const Mat2 hinv0 = h0.inverse();
  std::vector<Vec2> s0;
  for (std::size_t g = 0; g < s.grains.size(); ++g) s0.push_back(hinv0 * Vec2{s.grains.x[g], s.grains.y[g]});
  const long long n = 2000;
  Mat2 expected = h0;
  const Mat2 step = Mat2::identity() + s.dt * l;
  for (long long i = 0; i < n; ++i) expected = step * expected;
  advance(s, n);
  EXPECT_NEAR(s.cell.h.xx, expected.xx, 1e-12);
  EXPECT_NEAR(s.cell.h.xy, expected.xy, 1e-12);
  EXPECT_NEAR(s.cell.h.yx, expected.yx, 1e-12);
  EXPECT_NEAR(s.cell.h.yy, expected.yy, 1e-12);
  const Mat2 hinv = s.cell.h.inverse();
  for (std::size_t g = 0; g < s.grains.size(); ++g) {
    const Vec2 red = hinv * Vec2{s.grains.x[g], s.grains.y[g]};
    const double dx = red.x - s0[g].x, dy = red.y - s0[g].y;
    EXPECT_NEAR(dx - std::round(dx), 0.0, 1e-11) << "grain " << g;
    EXPECT_NEAR(dy - std::round(dy), 0.0, 1e-11) << "grain " << g;
  }
  // Area change: det H_n / det H_0.
  std::vector<long long> scratch;
  const Observation o = observe(s, scratch);
  EXPECT_NEAR(o.area, expected.det(), 1e-12);
}

// Wall box: the four walls move at +-rate * size / 2 each step, so each size shrinks by (1 - r dt)
// per step exactly like the periodic cell; grains stay where they are.
TEST(BiaxialAffine, WallBoxShrinksAtTheImposedRate) {
  const std::string walls =
      "[[wall]]\nname = \"left\"\npoint = [0.0, 0.0]\nnormal = [1.0, 0.0]\n"
      "[[wall]]\nname = \"right\"\npoint = [1.0, 0.0]\nnormal = [-1.0, 0.0]\n"
      "[[wall]]\nname = \"bottom\"\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n"
      "[[wall]]\nname = \"top\"\npoint = [0.0, 0.8]\nnormal = [0.0, -1.0]\n";
  LoadedScene ls = read_scene_text(
      scene_text(walls, "[[engine]]\ntype = \"biaxial_protocol\"\nboundary = \"walls\"\ncompact_rate = 2.0\n"), "<affine>",
      ".");
  Scene& s = ls.scene;
  setup_engines(s);
  const long long n = 1000;
  advance(s, n);
  const double f = std::pow(1.0 - 2.0 * s.dt, static_cast<double>(n));
  std::vector<long long> scratch;
  const Observation o = observe(s, scratch);
  EXPECT_NEAR(o.width, f * 1.0, 1e-12);
  EXPECT_NEAR(o.height, f * 0.8, 1e-12);
  EXPECT_NEAR(o.eps_a, -static_cast<double>(n) * std::log1p(-2.0 * s.dt), 1e-12);
  EXPECT_NEAR(o.eps_v, f * f - 1.0, 1e-12);
  // The box shrinks about its centre.
  EXPECT_NEAR(s.walls[0].point.x + s.walls[1].point.x, 1.0, 1e-12);
  EXPECT_EQ(s.grains.x[0], 0.2);
}

// Per-stage friction: <stage>_mu is handed to the laws through ContactModel::override_friction while that
// stage runs, and the law's own mu (0.5 here) in a stage that gives none; read back as the law's
// slip limit for a unit normal force. Stage boundaries here: compact ends after compact_steps = 5;
// equilibrate, with no contacts at all, ends at its first check.
TEST(BiaxialAffine, FrictionPerStage) {
  LoadedScene ls = read_scene_text(
      scene_text("[cell]\nperiodic = true\nsize = [1.0, 0.8]\n",
                 "[[engine]]\ntype = \"biaxial_protocol\"\ncompact_steps = 5\ncompact_mu = 0.0\nequilibrate_mu = 0.25\n"
                 "allow_unjammed_equilibrium = true\n"
                 "check_interval = 20\n"),
      "<friction>", ".");
  Scene& s = ls.scene;
  setup_engines(s);
  ASSERT_STREQ(s.engines[1]->type(), "linear_spring");
  const auto& law = dynamic_cast<const ContactModel&>(*s.engines[1]);
  auto mu = [&]() { return law.slip_limit(s, 1.0, false); };
  advance(s, 3);
  EXPECT_EQ(current_stage(s).name, "compact");
  EXPECT_EQ(mu(), 0.0);
  advance(s, 7);
  EXPECT_EQ(current_stage(s).name, "equilibrate");
  EXPECT_EQ(mu(), 0.25);
  EXPECT_EQ(s.cell.velocity_gradient.xx, 0.0);  // zero strain rate
  advance(s, 30);
  EXPECT_EQ(current_stage(s).name, "consolidate");
  EXPECT_EQ(current_stage(s).index, 2);
  EXPECT_EQ(mu(), 0.5);
}
