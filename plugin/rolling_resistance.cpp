#include "plugin/rolling_resistance.hpp"

#include <algorithm>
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
  // The nearest law before this engine runs the moments in its pass (its setup, earlier in the
  // list, forgot any previous attachment).
  RollingHost* host = nullptr;
  for (const auto& e : scene.engines) {
    if (e.get() == this) break;
    if (auto* h = dynamic_cast<RollingHost*>(e.get())) host = h;
  }
  if (!host) throw std::invalid_argument("rolling_resistance needs a contact law listed before it");
  host->attach_rolling(this);
}

}  // namespace clump2d
