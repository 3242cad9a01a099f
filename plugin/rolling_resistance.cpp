#include "plugin/rolling_resistance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/scene.hpp"

namespace clump2d {

RollingResistance::RollingResistance(ParamValues p)
    : Engine(std::move(p)), mu_r_(params_.number("mu_r")), kr_factor_(params_.number("kr_factor")) {}

std::vector<ParamSpec> RollingResistance::param_specs() {
  return {number("mu_r", "-", std::nullopt, 0.0, 10.0,
                 "rolling friction coefficient: |M| <= mu_r R |Fn| (LIGGGHTS coefficientRollingFriction)"),
          number("kr_factor", "-", 1.0, 0.0, 1e6,
                 "rolling stiffness kr = kr_factor * ks * R^2, ks the law's tangential stiffness (LIGGGHTS epsd2: 1); "
                 "critical_timestep (listed after this engine) counts it on the rotation")};
}

void RollingResistance::setup(Scene& scene) {
  // The laws listed before this engine set the scene's stiffness in their setup.
  ks_ = scene.stiffness.ks;
  if (!(ks_ > 0.0))
    throw std::invalid_argument("rolling_resistance needs a contact law listed before it (its tangential stiffness sets kr)");
  // critical_timestep (listed after it: the reader checks) counts the moment spring on the rotation.
  scene.stiffness.kr_factor = std::max(scene.stiffness.kr_factor, kr_factor_);
}

void RollingResistance::step(Scene& scene) {
  scene.ensure_pair_keys();
  const auto& el = scene.elements;
  auto& gr = scene.grains;
  const double dt = scene.dt;
  const std::size_t offset = history_offset_;
  double elastic = 0.0, dissipated = 0.0;
  const double now = static_cast<double>(scene.step);
  // One contact (h: its moment and last step): the moment on b, or on the element against a
  // wall, is -M after this.
  auto moment = [&](double* h, double w_rel, double reff, double fn) {
    double& m = h[0];
    if (h[1] != now - 1.0) m = 0.0;  // a new contact
    h[1] = now;
    const double kr = kr_factor_ * ks_ * reff * reff;
    m += kr * w_rel * dt;
    const double cap = std::fabs(fn) * reff * mu_r_;
    const double mag = std::fabs(m);
    if (mag > cap) {
      if (kr > 0.0) dissipated += cap * (mag - cap) / kr;
      m *= mag > 0.0 ? cap / mag : 0.0;
    }
    if (kr > 0.0) elastic += 0.5 * m * m / kr;
    return m;
  };
  for (const std::uint32_t i : scene.touching_pairs) {
    const ElementPair& p = scene.pairs[i];
    const int ga = el.grain[p.a], gb = el.grain[p.b];
    const double ra = el.radius[p.a], rb = el.radius[p.b];
    const double m = moment(scene.pair_history_row(i) + offset, gr.omega[gb] - gr.omega[ga], ra * rb / (ra + rb), p.normal_force);
    gr.torque[gb] -= m;
    gr.torque[ga] += m;
  }
  for (std::size_t w = 0; w < scene.wall_pairs.size(); ++w) {
    const WallPair& p = scene.wall_pairs[w];
    if (!p.touching) continue;
    const int g = el.grain[p.element];
    gr.torque[g] -= moment(scene.wall_pair_history_row(w) + offset, gr.omega[g], el.radius[p.element], p.normal_force);
  }
  scene.elastic_energy += elastic;
  scene.energy.friction_dissipation += dissipated;
}

}  // namespace clump2d
