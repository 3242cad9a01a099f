// Stress check: hand-built configurations with known contact forces give the Love-Weber stress
// sigma = (1/A) sum f (x) l computed by hand, including contacts across the periodic boundary
// (branch vectors to the right image, not across the cell) and a clump whose element is not at
// its centroid; and, for a wall box, the wall contacts' part -f (x) arm and the wall stress.
// All grains are at rest, so the first step's forces are purely normal, f = kn * overlap * n.
// Tolerances: 1e-9 relative (the hand values use the same doubles, the engine sums in another order).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "core/engine.hpp"
#include "protocols/observables.hpp"
#include "protocols/biaxial_measure.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

using namespace clump2d;

namespace {

constexpr double kKn = 1e6;  // N/m per m

std::string grain(double x, double y, double r) {
  std::ostringstream o;
  o.precision(17);
  o << "[[grain]]\nelements = [[" << x << ", " << y << ", " << r << "]]\n";
  return o.str();
}

void first_forces(Scene& s) {
  setup_engines(s);
  s.reset_forces();
  // collider, law (the integrator is not run: positions stay as built)
  s.engines[0]->step(s);
  s.engines[1]->step(s);
}

const char* kEngines =
    "[[engine]]\ntype = \"verlet_collider\"\n"
    "[[engine]]\ntype = \"linear_spring\"\nkn = 1e6\nks = 1e6\nmu = 0.5\n"
    "[[engine]]\ntype = \"leapfrog\"\n";

}  // namespace

TEST(BiaxialStress, PeriodicLoveStressByHand) {
  std::string text = "[scene]\nsteps = 10\ndt = 1e-6\nallow_initial_overlap = true\n[cell]\nperiodic = true\nsize = [1.0, 1.0]\n";
  text += grain(0.02, 0.5, 0.05) + grain(0.93, 0.5, 0.05);    // A-B across x: |l| = 0.09
  text += grain(0.5, 0.03, 0.05) + grain(0.5, 0.96, 0.05);    // C-D across y: |l| = 0.07
  text += grain(0.98, 0.98, 0.05) + grain(0.03, 0.03, 0.05);  // E-F across the corner: l = (0.05, 0.05)
  // G: a clump of two discs straddling x = 1; H touches G's second disc through the x boundary.
  text += "[[grain]]\nelements = [[0.94, 0.3, 0.04], [0.99, 0.3, 0.03]]\n";
  text += grain(0.03, 0.33, 0.04);
  text += kEngines;
  LoadedScene ls = read_scene_text(text, "<stress>", ".");
  Scene& s = ls.scene;
  first_forces(s);

  int touching = 0;
  for (const ElementPair& p : s.pairs) touching += p.touching ? 1 : 0;
  ASSERT_EQ(touching, 4);

  // Hand values: sum fn n (x) l over the four contacts; for single discs l = the centre separation.
  double sxx = 0, syy = 0, sxy = 0, syx = 0;
  auto add = [&](double nx, double ny, double overlap, double lx, double ly) {
    const double fn = kKn * overlap;
    sxx += fn * nx * lx;
    sxy += fn * nx * ly;
    syx += fn * ny * lx;
    syy += fn * ny * ly;
  };
  add(1, 0, 0.1 - 0.09, 0.09, 0.0);
  add(0, 1, 0.1 - 0.07, 0.0, 0.07);
  const double d_ef = std::sqrt(2.0) * 0.05;
  add(M_SQRT1_2, M_SQRT1_2, 0.1 - d_ef, 0.05, 0.05);
  // G-H: normal from G's disc (0.99, 0.3) to H's image (1.03, 0.33): (0.8, 0.6), distance 0.05.
  // Branch from G's centroid (on y = 0.3, between its discs) to H's image.
  const double gx = s.grains.x[6], gy = s.grains.y[6];
  ASSERT_NEAR(gy, 0.3, 1e-12);
  ASSERT_GT(gx, 0.94);
  ASSERT_LT(gx, 0.99);
  add(0.8, 0.6, 0.07 - 0.05, 1.03 - gx, 0.33 - gy);

  std::vector<long long> scratch;
  const Observation o = observe(s, scratch);
  EXPECT_NEAR(o.sxx, sxx, 1e-9 * std::fabs(sxx));
  EXPECT_NEAR(o.syy, syy, 1e-9 * std::fabs(syy));
  EXPECT_NEAR(o.sxy, 0.5 * (sxy + syx), 1e-9 * std::fabs(sxx));
  const Stress2 love = love_stress(s, 1.0, false);
  EXPECT_NEAR(love.xx, sxx, 1e-9 * std::fabs(sxx));
  EXPECT_NEAR(love.yy, syy, 1e-9 * std::fabs(syy));
  // A branch vector across the cell (0.91 instead of 0.09) would make A-B's term ten times larger:
  // check it separately through the pair's image index.
  for (const ElementPair& p : s.pairs) {
    if (!p.touching) continue;
    const int ga = s.elements.grain[p.a], gb = s.elements.grain[p.b];
    if ((ga == 0 && gb == 1) || (ga == 1 && gb == 0)) {
      EXPECT_EQ(std::abs(p.image_x) + std::abs(p.image_y), 1);
    }
    if ((ga == 4 && gb == 5) || (ga == 5 && gb == 4)) {
      EXPECT_EQ(std::abs(p.image_x), 1);
      EXPECT_EQ(std::abs(p.image_y), 1);
    }
  }
  // Newton's third law: the net force on all grains vanishes.
  double fx = 0, fy = 0;
  for (std::size_t g = 0; g < s.grains.size(); ++g) {
    fx += s.grains.fx[g];
    fy += s.grains.fy[g];
  }
  EXPECT_NEAR(fx, 0.0, 1e-9 * kKn * 0.01);
  EXPECT_NEAR(fy, 0.0, 1e-9 * kKn * 0.01);
}

TEST(BiaxialStress, WallBoxLoveAndWallStress) {
  // One disc r = 0.05 at (0.5, 0.5) squeezed between left and right walls 0.098 apart (overlap
  // 0.001 each); bottom and top walls far away. Love: each wall contact adds -f (x) arm with
  // arm = (r - delta/2) towards the wall, so sigma_xx = 2 kn delta (r - delta/2) / (W H).
  // Wall stress: kn delta / H on each side wall.
  std::string text = "[scene]\nsteps = 10\ndt = 1e-6\n";
  text +=
      "[[wall]]\nname = \"left\"\npoint = [0.451, 0.0]\nnormal = [1.0, 0.0]\n"
      "[[wall]]\nname = \"right\"\npoint = [0.549, 0.0]\nnormal = [-1.0, 0.0]\n"
      "[[wall]]\nname = \"bottom\"\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n"
      "[[wall]]\nname = \"top\"\npoint = [0.0, 1.0]\nnormal = [0.0, -1.0]\n";
  text += grain(0.5, 0.5, 0.05);
  text += kEngines;
  LoadedScene ls = read_scene_text(text, "<stress>", ".");
  Scene& s = ls.scene;
  first_forces(s);
  const double delta = 0.05 - 0.049, w = 0.098, h = 1.0;
  const double fn = kKn * delta;
  std::vector<long long> scratch;
  const Observation o = observe(s, scratch);
  EXPECT_NEAR(o.sxx, 2.0 * fn * (0.05 - 0.5 * delta) / (w * h), 1e-9 * o.sxx);
  EXPECT_NEAR(o.syy, 0.0, 1e-12);
  EXPECT_NEAR(o.sxx_wall, fn / h, 1e-9 * fn);
  const WallBox box = find_wall_box(s);
  const Stress2 ws = wall_stress(s, box);
  EXPECT_NEAR(ws.xx, fn / h, 1e-9 * fn);
  // Servo stiffness of the box: two wall contacts, (1 + 1) kn W / (4 H).
  const Vec2 k = servo_stiffness(s, box, false);
  EXPECT_NEAR(k.x, 2.0 * kKn * w / (4.0 * h), 1e-9 * kKn);
  EXPECT_EQ(k.y, 0.0);
}

// Affine stiffness of the periodic servo: for the single contact A-B along x of length l, an
// affine strain increment d_eps of x changes the overlap by l d_eps and sigma_xx by kn l^2 d_eps / A.
TEST(BiaxialStress, AffineStiffnessOfOneContact) {
  std::string text = "[scene]\nsteps = 10\ndt = 1e-6\nallow_initial_overlap = true\n[cell]\nperiodic = true\nsize = [1.0, 1.0]\n";
  text += grain(0.02, 0.5, 0.05) + grain(0.93, 0.5, 0.05);
  text += kEngines;
  LoadedScene ls = read_scene_text(text, "<stress>", ".");
  Scene& s = ls.scene;
  // No protocol listed asks for the servo's sums: the law does not compute them.
  first_forces(s);
  EXPECT_EQ(s.axis_stiffness_sum.x, 0.0);
  // Asked for (as biaxial_protocol's setup does), the law's pass adds them.
  s.axis_sums_requested = true;
  s.reset_forces();
  s.engines[1]->step(s);
  const Vec2 k = servo_stiffness(s, {}, true);
  EXPECT_NEAR(k.x, kKn * 0.09 * 0.09, 1e-9 * kKn * 0.0081);
  EXPECT_NEAR(k.y, 0.0, 1e-20);
  // Check against a finite affine strain of the cell and grains.
  const double before = love_stress(s, 1.0, false).xx;
  const double de = 1e-6;
  s.cell.h.xx *= (1.0 - de);
  for (std::size_t g = 0; g < s.grains.size(); ++g) s.grains.x[g] *= (1.0 - de);
  s.update_all_element_positions();
  s.reset_forces();
  s.engines[1]->step(s);
  const double area = s.cell.h.det();
  const double after = love_stress(s, area, false).xx;
  // sigma = kn (0.1 - l') l' / A' with l' = 0.09 (1 - de): the tangent is the affine stiffness up to O(de).
  EXPECT_NEAR((after - before) / de, k.x, 0.02 * k.x);
}
