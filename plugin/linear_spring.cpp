#include "plugin/linear_spring.hpp"

#include "core/scene.hpp"

namespace clump2d {

LinearSpringKernel::LinearSpringKernel(const ParamValues& p)
    : kn_(p.number("kn")),
      ks_(p.number("ks")),
      mu_(p.number("mu")),
      wall_mu_(p.given("wall_mu") ? p.number("wall_mu") : p.number("mu")),
      cohesion_(p.given("cohesion") ? p.number("cohesion") : 0.0),
      cohesive_(p.given("cohesion")) {}

std::vector<ParamSpec> LinearSpringKernel::param_specs() {
  return {
      positive("kn", "N/m^2 (N/m per m of thickness)", std::nullopt, "normal contact stiffness"),
      positive("ks", "N/m^2 (N/m per m of thickness)", std::nullopt, "tangential contact stiffness"),
      number("mu", "-", std::nullopt, 0.0, 100.0, "inter-element friction coefficient"),
      optional_number("wall_mu", "-", 0.0, 100.0, "element-wall friction coefficient (absent = mu)"),
      optional_number("cohesion", "N/m (per m of thickness)", 0.0, 1e300,
                      "tensile strength of a formed contact and cohesive part of the shear limit (absent = no cohesion)"),
  };
}

LinearSpringKernel::Step LinearSpringKernel::prepare(const Scene& scene, double friction_override) const {
  // A protocol stage may override the element friction (e.g. a frictionless compaction); the
  // walls keep wall_mu.
  return {scene.dt, friction_override >= 0.0 ? friction_override : mu_};
}

}  // namespace clump2d
