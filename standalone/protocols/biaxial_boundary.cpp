// The boundary interface's shared parts: the area and density of a cell or box, the plain servo,
// and the factory from the `boundary` key.
#include "protocols/biaxial_boundary.hpp"

#include "protocols/circular_boundary.hpp"
#include "protocols/periodic_cell_boundary.hpp"
#include "protocols/wall_box_boundary.hpp"

namespace clump2d {

double BiaxialBoundary::area(const Scene& scene) const {
  const Vec2 size = domain(scene);
  return size.x * size.y;
}

double BiaxialBoundary::compaction_stress(const Scene& scene, double area, Vec2 rates) const {
  return controlled_stress(scene, area, rates).mean();
}

double BiaxialBoundary::solids_area(const Scene& scene) const {
  double total = 0.0;
  for (double a : scene.grains.area) total += a;
  return total;
}

double BiaxialBoundary::solid_fraction(const Scene& scene, double area) const {
  const double total = solids_area(scene);
  return area > 0.0 ? total / area : 0.0;
}

Vec2 BiaxialBoundary::servo_rates(const Scene& scene, AxisServos& servos, double sigma0, const Stress2& s,
                                  ServoAxes axes) {
  Vec2 r{0.0, 0.0};
  if (axes.x) r.x = servos.x.rate(sigma0, s.xx, servos.stiffness.x, scene.dt);
  if (axes.y) r.y = servos.y.rate(sigma0, s.yy, servos.stiffness.y, scene.dt);
  return r;
}

std::unique_ptr<BiaxialBoundary> make_biaxial_boundary(const std::string& name, bool kinetic, bool love_in_box,
                                                       double circular_layer, double circular_margin,
                                                       double circular_servo_time) {
  if (name == "circular")
    return std::make_unique<CircularBoundary>(kinetic, circular_layer, circular_margin, circular_servo_time);
  if (name == "walls") return std::make_unique<WallBoxBoundary>(kinetic, love_in_box);
  return std::make_unique<PeriodicCellBoundary>(kinetic);
}

}  // namespace clump2d
