#include "protocols/biaxial_measure.hpp"

#include <cmath>

#include "core/contact_kinematics.hpp"

namespace clump2d {

WallBox find_wall_box(const Scene& scene) {
  WallBox b;
  for (int i = 0; i < static_cast<int>(scene.walls.size()); ++i) {
    const std::string& n = scene.walls[static_cast<std::size_t>(i)].name;
    if (n == "left") b.left = i;
    else if (n == "right") b.right = i;
    else if (n == "bottom") b.bottom = i;
    else if (n == "top") b.top = i;
  }
  return b;
}

Vec2 biaxial_domain(const Scene& scene, const WallBox& box) {
  if (scene.cell.periodic) {
    const Mat2& h = scene.cell.h;
    return {std::hypot(h.xx, h.yx), std::hypot(h.xy, h.yy)};
  }
  if (!box.complete()) return {0.0, 0.0};
  const Wall& l = scene.walls[static_cast<std::size_t>(box.left)];
  const Wall& r = scene.walls[static_cast<std::size_t>(box.right)];
  const Wall& b = scene.walls[static_cast<std::size_t>(box.bottom)];
  const Wall& t = scene.walls[static_cast<std::size_t>(box.top)];
  return {dot(r.point - l.point, l.normal), dot(t.point - b.point, b.normal)};
}

Stress2 love_stress(const Scene& scene, double area, bool kinetic) {
  Stress2 s;
  if (!(area > 0.0)) return s;
  const Mat2& v = scene.contact_virial;
  double kxx = 0.0, kyy = 0.0, kxy = 0.0;
  if (kinetic) {
    const auto& g = scene.grains;
    for (std::size_t i = 0; i < g.size(); ++i) {
      kxx += g.mass[i] * g.vx[i] * g.vx[i];
      kyy += g.mass[i] * g.vy[i] * g.vy[i];
      kxy += g.mass[i] * g.vx[i] * g.vy[i];
    }
  }
  s.xx = (v.xx + kxx) / area;
  s.yy = (v.yy + kyy) / area;
  s.xy = (0.5 * (v.xy + v.yx) + kxy) / area;
  return s;
}

Stress2 wall_stress(const Scene& scene, const WallBox& box) {
  Stress2 s;
  if (!box.complete()) return s;
  const Vec2 size = biaxial_domain(scene, box);
  // The grains push each wall against its normal: the force on the wall is along -normal.
  auto push = [&](int i) {
    const Wall& w = scene.walls[static_cast<std::size_t>(i)];
    return -dot(w.force, w.normal);
  };
  if (size.y > 0.0) s.xx = 0.5 * (push(box.left) + push(box.right)) / size.y;
  if (size.x > 0.0) s.yy = 0.5 * (push(box.bottom) + push(box.top)) / size.x;
  return s;
}

Vec2 servo_stiffness(const Scene& scene, const WallBox& box, bool periodic) {
  if (periodic) {
    // The spring laws sum (kn n_x^2 + ks n_y^2) l_x^2 and the y twin over their touching pairs in
    // their own pass (Scene::axis_stiffness_sum, each law with its own kn, ks): a second pass over
    // the contacts here cost 15 % of a shear step at 1000 grains.
    const double area = std::fabs(scene.cell.h.det());
    if (!(area > 0.0)) return {0.0, 0.0};
    // The stress change per unit strain increment over one step is elastic k plus viscous c / dt
    // (the dashpots answer the new rate at once; Scene::axis_viscosity_sum).
    const double inv_dt = scene.dt > 0.0 ? 1.0 / scene.dt : 0.0;
    return {(scene.axis_stiffness_sum.x + scene.axis_viscosity_sum.x * inv_dt) / area,
            (scene.axis_stiffness_sum.y + scene.axis_viscosity_sum.y * inv_dt) / area};
  }
  if (!box.complete()) return {0.0, 0.0};
  const double kn = scene.stiffness.kn;
  int count[4] = {0, 0, 0, 0};
  const int ids[4] = {box.left, box.right, box.bottom, box.top};
  for (const WallPair& p : scene.wall_pairs) {
    if (!p.touching) continue;
    for (int k = 0; k < 4; ++k)
      if (p.wall == ids[k]) ++count[k];
  }
  const Vec2 size = biaxial_domain(scene, box);
  if (!(size.x > 0.0) || !(size.y > 0.0)) return {0.0, 0.0};
  return {(count[0] + count[1]) * kn * size.x / (4.0 * size.y), (count[2] + count[3]) * kn * size.y / (4.0 * size.x)};
}

}  // namespace clump2d
