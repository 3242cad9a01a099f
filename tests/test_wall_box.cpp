// [[wall]] box = margin (run/wall_box.hpp): four walls around the grains as placed, and the open
// domain ([cell] periodic = false without a size, as no [cell]); docs/scene-format.md.
#include <gtest/gtest.h>

#include <string>

#include "core/input_error.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

namespace clump2d {
namespace {

const std::string kGrains = R"(
[scene]
steps = 100
dt = 1e-5
[[grain]]
elements = [[0.0, 0.0, 0.01], [0.015, 0.0, 0.01]]
[[grain]]
elements = [[0.05, 0.03, 0.01]]
[[grain]]
elements = [[0.1, 0.0, 0.012]]
)";
const std::string kEngines = R"(
[[engine]]
type = "verlet_collider"
[[engine]]
type = "linear_spring"
kn = 1e6
ks = 1e6
mu = 0.3
[[engine]]
type = "gravity"
acceleration = [0.0, -9.81]
[[engine]]
type = "local_damping"
lambda = 0.3
[[engine]]
type = "leapfrog"
)";

LoadedScene read(const std::string& middle) { return read_scene_text(kGrains + middle + kEngines, "<wall_box>", "."); }

std::string refusal(const std::string& middle) {
  try {
    read(middle);
  } catch (const InputError& e) {
    return e.key() + ": " + e.reason();
  }
  return "";
}

TEST(WallBox, FourWallsAtTheMarginOutsideTheElements) {
  LoadedScene ls = read("[[wall]]\nbox = 0.005\n");
  const Scene& s = ls.scene;
  ASSERT_EQ(s.walls.size(), 4u);
  // Elements span x in [-0.01, 0.112], y in [-0.012, 0.04] (m).
  EXPECT_EQ(s.walls[0].name, "left");
  EXPECT_NEAR(s.walls[0].point.x, -0.015, 1e-15);
  EXPECT_EQ(s.walls[0].normal.x, 1.0);
  EXPECT_EQ(s.walls[1].name, "right");
  EXPECT_NEAR(s.walls[1].point.x, 0.117, 1e-15);
  EXPECT_EQ(s.walls[1].normal.x, -1.0);
  EXPECT_EQ(s.walls[2].name, "bottom");
  EXPECT_NEAR(s.walls[2].point.y, -0.017, 1e-15);
  EXPECT_EQ(s.walls[2].normal.y, 1.0);
  EXPECT_EQ(s.walls[3].name, "top");
  EXPECT_NEAR(s.walls[3].point.y, 0.045, 1e-15);
  EXPECT_EQ(s.walls[3].normal.y, -1.0);
  EXPECT_FALSE(s.cell.periodic);
}

TEST(WallBox, GrainsSettleInsideTheBox) {
  LoadedScene ls = read("[[wall]]\nbox = 0.0\n");
  Scene& s = ls.scene;
  setup_engines(s);
  for (int i = 0; i < 20000; ++i) step_once(s);  // 0.2 s: the grains fall 17 mm at most, onto the bottom wall
  s.update_all_element_positions();
  for (std::size_t e = 0; e < s.elements.size(); ++e) {
    const double r = s.elements.radius[e];
    // Penetration into a wall stays a small fraction of the radius (kn = 1e6 N/m, weight ~ 2 N/m).
    EXPECT_GT(s.elements.wy[e] - r, s.walls[2].point.y - 0.1 * r) << "element " << e;
    EXPECT_GT(s.elements.wx[e] - r, s.walls[0].point.x - 0.1 * r);
    EXPECT_LT(s.elements.wx[e] + r, s.walls[1].point.x + 0.1 * r);
  }
}

TEST(WallBox, Refusals) {
  EXPECT_NE(refusal("[cell]\nperiodic = true\nsize = [0.3, 0.3]\n[[wall]]\nbox = 0.01\n").find("periodic cell"), std::string::npos);
  EXPECT_NE(refusal("[[wall]]\nbox = -0.01\n").find("wall[0].box"), std::string::npos);
  EXPECT_NE(refusal("[[wall]]\nbox = 0.01\npoint = [0, 0]\n").find("wall[0].point"), std::string::npos);
  EXPECT_NE(refusal("[[wall]]\nname = \"left\"\npoint = [-1, 0]\nnormal = [1, 0]\n[[wall]]\nbox = 0.01\n").find("already has a wall named 'left'"),
            std::string::npos);
  EXPECT_NE(refusal("[[wall]]\nbox = nan\n").find("wall[0].box"), std::string::npos);
}

TEST(OpenDomain, CellPeriodicFalseWithoutSizeIsTheOpenDomain) {
  // As a dict scene's "cell": {"periodic": False}: it read "cell size must be positive".
  LoadedScene ls = read("[cell]\nperiodic = false\n");
  EXPECT_FALSE(ls.scene.cell.periodic);
  EXPECT_EQ(ls.scene.cell.h.det(), 0.0);
  // A periodic cell still needs its size, and the message says how to get an open domain.
  const std::string r = refusal("[cell]\nperiodic = true\n");
  EXPECT_NE(r.find("cell.size"), std::string::npos) << r;
  EXPECT_NE(r.find("open domain"), std::string::npos) << r;
}

}  // namespace
}  // namespace clump2d
