#include "protocols/circular_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/input_error.hpp"
#include "protocols/observables.hpp"

namespace clump2d {

CircularBoundary::CircularBoundary(bool kinetic, double layer, double margin, double servo_time)
    : kinetic_(kinetic), servo_time_(servo_time) {
  specimen_.layer = layer;
  specimen_.margin = margin;
}

void CircularBoundary::setup(Scene& scene, bool fresh, bool after_compaction) {
  if (scene.cell.periodic)
    throw InputError(scene.scene_file, "biaxial_protocol.boundary",
                     "boundary = \"circular\" is an open specimen and cannot run in a periodic cell (drop [cell] or set "
                     "[cell] periodic = false; generate with [assembly] region = \"circle\")");
  if (!scene.walls.empty())
    throw InputError(scene.scene_file, "biaxial_protocol.boundary",
                     "boundary = \"circular\" drives its outer layer of grains: the scene must have no [[wall]]");
  bounding_radius_.assign(scene.grains.size(), 0.0);
  for (std::size_t g = 0; g < scene.grains.size(); ++g) {
    const int e0 = scene.grains.first_element[g], e1 = e0 + scene.grains.element_count[g];
    for (int e = e0; e < e1; ++e)
      bounding_radius_[g] = std::max(bounding_radius_[g], std::hypot(scene.elements.wx[e] - scene.grains.x[g],
                                                                     scene.elements.wy[e] - scene.grains.y[g]) +
                                                              scene.elements.radius[e]);
  }
  if (!fresh) return;
  init_specimen(scene, specimen_);
  // Starting after compaction (e.g. --from a prep state): the layer exists from the start.
  if (after_compaction) select_layer(scene, specimen_, false);
  std::fprintf(stderr, "biaxial_protocol: circular specimen R = %.4g m, d_max = %.4g m, centre (%.4g, %.4g) m%s\n",
               specimen_.radius, specimen_.d_max, specimen_.centre.x, specimen_.centre.y,
               after_compaction ? "" : " (outer layer selected when compaction ends)");
  if (specimen_.measure_radius() <= 0.0)
    throw InputError(scene.scene_file, "biaxial_protocol.circular_margin",
                     "the measurement circle is empty: R - (circular_layer + circular_margin) d_max <= 0 (R = " +
                         std::to_string(specimen_.radius) + " m, d_max = " + std::to_string(specimen_.d_max) +
                         " m); use more grains or a thinner layer / margin");
}

Vec2 CircularBoundary::domain(const Scene& /*scene*/) const {
  // The driven boundary's extent: the setup diameter stretched by F (diagonal: L has no shear).
  return {2.0 * specimen_.setup_radius * specimen_.F.xx, 2.0 * specimen_.setup_radius * specimen_.F.yy};
}

Stress2 CircularBoundary::controlled_stress(const Scene& scene, double /*area*/, Vec2 rates) const {
  return interior_love_stress(scene, specimen_, kinetic_, Mat2{-rates.x, 0.0, 0.0, -rates.y});
}

double CircularBoundary::solid_fraction(const Scene& scene, double /*area*/) const {
  return measured_solid_fraction(scene, specimen_);
}

void CircularBoundary::enter_stage(Scene& scene, int stage) {
  if (stage == 0 || specimen_.selected) return;
  const int n = select_layer(scene, specimen_, true);
  std::fprintf(stderr, "biaxial_protocol: circular: %d of %zu grains in the driven layer (R = %.4g m, d_max = %.4g m), "
               "measurement radius %.4g m\n", n, scene.grains.size(), specimen_.radius, specimen_.d_max,
               specimen_.measure_radius());
}

void CircularBoundary::constrain_to_circle(Scene& scene, const Mat2& L) {
  // Compaction before the layer exists: a frictionless circle of radius F R_setup moving with the
  // field, as a velocity constraint. A grain whose bounding circle reaches it and whose radial
  // velocity after this step's kick would exceed the circle's gets that radial velocity (its
  // tangential velocity is kept); the kick is compensated so that after the integrator it moves
  // exactly with the circle. The constraint's work is the kinetic energy it changes, booked as
  // boundary work.
  auto& g = scene.grains;
  const Vec2 c = specimen_.centre;
  const double rb_limit = specimen_.F.xx * specimen_.setup_radius;
  double work = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Vec2 d{g.x[i] - c.x, g.y[i] - c.y};
    const double r = norm(d);
    if (!(r > 0.0) || r + bounding_radius_[i] < rb_limit) continue;
    const Vec2 n = (1.0 / r) * d;
    const double target = dot(L * d, n);                                            // m/s, the circle's radial velocity
    const double kick = dot(Vec2{g.fx[i], g.fy[i]}, n) * g.inv_mass[i] * scene.dt;  // this step's radial kick
    const double vr = g.vx[i] * n.x + g.vy[i] * n.y;
    if (vr + kick <= target) continue;
    const double dv = (target - kick) - vr;
    const double vx0 = g.vx[i], vy0 = g.vy[i];
    g.vx[i] += dv * n.x;
    g.vy[i] += dv * n.y;
    work += 0.5 * g.mass[i] * (g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] - vx0 * vx0 - vy0 * vy0);
  }
  scene.energy.boundary_work += work;
}

void CircularBoundary::apply(Scene& scene, Vec2 rates) {
  const Mat2 L{-rates.x, 0.0, 0.0, -rates.y};
  const Mat2 inc = scene.dt * L;
  if (specimen_.selected) drive_layer(scene, specimen_, L);
  else constrain_to_circle(scene, L);
  // The boundary moves as the integrator will move it this step: x - c <- (I + L dt)(x - c).
  specimen_.F = (Mat2::identity() + inc) * specimen_.F;
}

Vec2 CircularBoundary::servo_stiffness(const Scene& scene) {
  // The inner loop's plant is the boundary tractions (circular_servo.hpp); the outer loop's time
  // constant follows the specimen's transit time.
  servo_.response_steps = specimen_response_steps(scene, specimen_, servo_time_);
  return boundary_layer_stiffness(scene, specimen_);
}

Vec2 CircularBoundary::servo_rates(const Scene& scene, AxisServos& servos, double sigma0, const Stress2& s,
                                   ServoAxes axes) {
  const Stress2 b = boundary_layer_stress(scene, specimen_);
  const double n = servo_.response_steps;
  Vec2 r{0.0, 0.0};
  if (axes.x) r.x = cascade_rate(servos.x, servo_.correction.x, sigma0, s.xx, b.xx, servos.stiffness.x, scene.dt, n);
  if (axes.y) r.y = cascade_rate(servos.y, servo_.correction.y, sigma0, s.yy, b.yy, servos.stiffness.y, scene.dt, n);
  return r;
}

void CircularBoundary::start_servo_from(const Scene& scene, const Stress2& s, double sigma0) {
  // The outer loop starts from the difference the margin ring makes now, not from 0, which would
  // first drive the boundary to sigma0 and unload an arched interior.
  servo_.start_from(s, boundary_layer_stress(scene, specimen_), sigma0);
}

bool CircularBoundary::refine_observation(const Scene& scene, Observation& o) const {
  const Vec2 size = domain(scene);
  o.width = size.x;
  o.height = size.y;
  o.area = specimen_.measure_area();
  const Stress2 s = interior_love_stress(scene, specimen_, false, Mat2::zero());
  o.sxx = s.xx;
  o.syy = s.yy;
  o.sxy = s.xy;
  // The wall columns hold the boundary-layer estimate (tractions of the driven layer).
  const Stress2 b = boundary_layer_stress(scene, specimen_);
  o.sxx_wall = b.xx;
  o.syy_wall = b.yy;
  o.solid_fraction = measured_solid_fraction(scene, specimen_);
  return true;
}

void CircularBoundary::save(StateWriter& w) const {
  specimen_.save(w);
  servo_.save(w);
}

void CircularBoundary::load(StateReader& r) {
  specimen_.load(r);
  servo_.load(r);
}

}  // namespace clump2d
