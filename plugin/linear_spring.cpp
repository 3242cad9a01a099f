#include "plugin/linear_spring.hpp"

#include "core/scene.hpp"

namespace clump2d {

LinearSpringKernel::LinearSpringKernel(const ParamValues& p)
    : kn_(p.number("kn")), ks_(p.number("ks")), friction_(p, CoulombFriction::Cohesion::optional) {}

std::vector<ParamSpec> LinearSpringKernel::param_specs() {
  std::vector<ParamSpec> specs{
      positive("kn", "N/m^2 (N/m per m of thickness)", std::nullopt, "normal contact stiffness"),
      positive("ks", "N/m^2 (N/m per m of thickness)", std::nullopt, "tangential contact stiffness"),
  };
  for (ParamSpec& s : CoulombFriction::param_specs("inter-element friction coefficient", CoulombFriction::Cohesion::optional))
    specs.push_back(std::move(s));
  return specs;
}

LinearSpringKernel::Step LinearSpringKernel::prepare(const Scene& scene, double friction_override) const {
  return {scene.dt, friction_.in_force(friction_override)};
}

}  // namespace clump2d
