#include "run/wall_box.hpp"

#include <algorithm>

#include "core/input_error.hpp"
#include "core/input_file.hpp"

namespace clump2d {

std::vector<ParamSpec> wall_box_specs() {
  return {number("box", "m", std::nullopt, 0.0, kMaxCoordinate,
                 "four walls (left, right, bottom, top) this far outside the bounding box of the grains as placed; "
                 "not with name, point, normal, velocity; not in a periodic cell")};
}

std::vector<Wall> wall_box_around_grains(Scene& s, double margin, const std::string& file, const std::string& key) {
  if (s.cell.periodic)
    throw InputError(file, key, "a wall box in a periodic cell: set [cell] periodic = false or leave [cell] out (open domain)");
  for (const Wall& w : s.walls)
    if (w.name == "left" || w.name == "right" || w.name == "bottom" || w.name == "top")
      throw InputError(file, key, "the scene already has a wall named '" + w.name + "' (a box makes left, right, bottom, top)");
  s.update_all_element_positions();
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (std::size_t e = 0; e < s.elements.size(); ++e) {
    const double r = s.elements.radius[e];
    xmin = std::min(xmin, s.elements.wx[e] - r);
    xmax = std::max(xmax, s.elements.wx[e] + r);
    ymin = std::min(ymin, s.elements.wy[e] - r);
    ymax = std::max(ymax, s.elements.wy[e] + r);
  }
  const double cx = 0.5 * (xmin + xmax), cy = 0.5 * (ymin + ymax);
  auto wall = [](const char* name, Vec2 point, Vec2 normal) {
    Wall w;
    w.name = name;
    w.point = point;
    w.normal = normal;
    return w;
  };
  return {wall("left", {xmin - margin, cy}, {1.0, 0.0}), wall("right", {xmax + margin, cy}, {-1.0, 0.0}),
          wall("bottom", {cx, ymin - margin}, {0.0, 1.0}), wall("top", {cx, ymax + margin}, {0.0, -1.0})};
}

}  // namespace clump2d
