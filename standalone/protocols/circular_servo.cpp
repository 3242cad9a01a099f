#include "protocols/circular_servo.hpp"

#include <algorithm>
#include <cmath>

#include "core/state_io.hpp"

namespace clump2d {

void CircularServo::save(StateWriter& w) const {
  w.f64(correction.x);
  w.f64(correction.y);
  w.f64(response_steps);
}

void CircularServo::load(StateReader& r) {
  correction.x = r.finite_f64("circular_servo.correction.x");
  correction.y = r.finite_f64("circular_servo.correction.y");
  // +inf would freeze the correction (cascade_rate divides by max(1, N)); NaN would read as 1.
  response_steps = r.finite_f64("circular_servo.response_steps");
}

void CircularServo::start_from(const Stress2& interior, const Stress2& boundary, double sigma0) {
  correction.x = std::clamp(boundary.xx - interior.xx, correction_floor(sigma0), correction_ceiling(sigma0));
  correction.y = std::clamp(boundary.yy - interior.yy, correction_floor(sigma0), correction_ceiling(sigma0));
}

double cascade_rate(StressServo& inner, double& correction, double sigma0, double interior, double boundary,
                    double boundary_stiffness, double dt, double response_steps) {
  if (std::fabs(inner.last_rate()) < inner.settings().max_rate) {
    correction = std::clamp(correction + (sigma0 - interior) / std::max(1.0, response_steps), correction_floor(sigma0),
                            correction_ceiling(sigma0));
  }
  return inner.rate(sigma0 + correction, boundary, boundary_stiffness, dt);
}

Vec2 boundary_layer_stiffness(const Scene& s, const CircularSpecimen& sp) {
  const double kn = s.stiffness.kn, ks = s.stiffness.ks;
  LayerContactEllipse ellipse(sp);  // the area of boundary_layer_stress
  double kxx = 0.0, kyy = 0.0;
  for_each_layer_contact(s, sp, [&](const ElementPair& p, const PairFrame& f, bool a_in_layer, Vec2 xc) {
    const int layer = a_in_layer ? f.grain_a : f.grain_b;
    const Vec2 xl{s.grains.x[layer] - sp.centre.x, s.grains.y[layer] - sp.centre.y};
    kxx += (kn * f.n.x * f.n.x + ks * f.t.x * f.t.x) * xl.x * xc.x;
    kyy += (kn * f.n.y * f.n.y + ks * f.t.y * f.t.y) * xl.y * xc.y;
    ellipse.add(std::hypot(p.normal_force, p.shear_force), xc);
  });
  const double area = ellipse.area();
  if (!(area > 0.0)) return {0.0, 0.0};
  return {std::max(0.0, kxx) / area, std::max(0.0, kyy) / area};
}

double specimen_response_steps(const Scene& s, const CircularSpecimen& sp, double transits) {
  const Vec2 e = specimen_affine_stiffness(s, sp);
  double mass = 0.0;
  for (double m : s.grains.mass) mass += m;
  const double r = sp.radius;
  const double rho = mass / (M_PI * r * r * sp.since_selection().det());
  const double e_mean = 0.5 * (e.x + e.y);
  const double steps = e_mean > 0.0 && s.dt > 0.0 ? transits * r / std::sqrt(e_mean / rho) / s.dt : 1.0;
  return std::max(1.0, steps);
}

}  // namespace clump2d
