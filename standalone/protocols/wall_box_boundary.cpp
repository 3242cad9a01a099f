#include "protocols/wall_box_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/input_error.hpp"

namespace clump2d {

void WallBoxBoundary::close_around_grains(Scene& scene) {
  const auto& el = scene.elements;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (std::size_t e = 0; e < el.size(); ++e) {
    x0 = std::min(x0, el.wx[e] - el.radius[e]);
    x1 = std::max(x1, el.wx[e] + el.radius[e]);
    y0 = std::min(y0, el.wy[e] - el.radius[e]);
    y1 = std::max(y1, el.wy[e] + el.radius[e]);
  }
  auto add = [&](const char* name, Vec2 point, Vec2 normal) {
    Wall w;
    w.name = name;
    w.point = point;
    w.normal = normal;
    scene.walls.push_back(w);
  };
  add("left", {x0, 0.0}, {1.0, 0.0});
  add("right", {x1, 0.0}, {-1.0, 0.0});
  add("bottom", {0.0, y0}, {0.0, 1.0});
  add("top", {0.0, y1}, {0.0, -1.0});
  box_ = find_wall_box(scene);
  scene.pairs_valid = false;
}

void WallBoxBoundary::setup(Scene& scene, bool /*fresh*/, bool /*after_compaction*/) {
  if (scene.cell.periodic)
    throw InputError(scene.scene_file, "biaxial_protocol.boundary",
                     "boundary = \"walls\" cannot run in a periodic cell (set [cell] periodic = false or drop it)");
  box_ = find_wall_box(scene);
  if (!box_.complete()) {
    if (box_.left >= 0 || box_.right >= 0 || box_.bottom >= 0 || box_.top >= 0)
      throw InputError(scene.scene_file, "wall",
                       "biaxial_protocol boundary = \"walls\": walls named left, right, bottom and top are all needed (or "
                       "none, to have them placed around the grains)");
    // No box in the scene: close the grains' bounding box with four frictionless walls.
    close_around_grains(scene);
  }
  auto expect = [&](int i, Vec2 n, const char* name) {
    const Vec2 m = scene.walls[static_cast<std::size_t>(i)].normal;
    if (std::fabs(m.x - n.x) > 1e-9 || std::fabs(m.y - n.y) > 1e-9)
      throw InputError(scene.scene_file, std::string("wall.") + name + ".normal",
                       std::string("biaxial_protocol: wall '") + name + "' must have normal (" + std::to_string(n.x) +
                           ", " + std::to_string(n.y) + ")");
  };
  expect(box_.left, {1, 0}, "left");
  expect(box_.right, {-1, 0}, "right");
  expect(box_.bottom, {0, 1}, "bottom");
  expect(box_.top, {0, -1}, "top");
}

Stress2 WallBoxBoundary::controlled_stress(const Scene& scene, double area, Vec2 /*rates*/) const {
  if (wall_control_) return wall_stress(scene, box_);
  return love_stress(scene, area, kinetic_);
}

double WallBoxBoundary::compaction_stress(const Scene& scene, double area, Vec2 /*rates*/) const {
  return love_stress(scene, area, kinetic_).mean();
}

void WallBoxBoundary::apply(Scene& scene, Vec2 rates) {
  const Vec2 size = biaxial_domain(scene, box_);
  auto& w = scene.walls;
  w[static_cast<std::size_t>(box_.left)].velocity = {0.5 * rates.x * size.x, 0.0};
  w[static_cast<std::size_t>(box_.right)].velocity = {-0.5 * rates.x * size.x, 0.0};
  w[static_cast<std::size_t>(box_.bottom)].velocity = {0.0, 0.5 * rates.y * size.y};
  w[static_cast<std::size_t>(box_.top)].velocity = {0.0, -0.5 * rates.y * size.y};
}

}  // namespace clump2d
