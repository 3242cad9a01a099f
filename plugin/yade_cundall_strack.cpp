#include "plugin/yade_cundall_strack.hpp"

#include "core/scene.hpp"

namespace clump2d {

YadeCundallStrackKernel::YadeCundallStrackKernel(const ParamValues& p)
    : kn_(p.number("kn")),
      ks_(p.number("ks")),
      friction_(p, CoulombFriction::Cohesion::none),
      avoid_ratcheting_(p.boolean("avoid_granular_ratcheting")) {}

std::vector<ParamSpec> YadeCundallStrackKernel::param_specs() {
  std::vector<ParamSpec> specs{
      positive("kn", "N/m^2 (N/m per m of thickness)", std::nullopt, "normal contact stiffness (YADE: kn * thickness)"),
      positive("ks", "N/m^2 (N/m per m of thickness)", std::nullopt,
               "tangential contact stiffness (YADE: ks * thickness)"),
  };
  for (ParamSpec& s : CoulombFriction::param_specs("friction coefficient tan(frictionAngle)", CoulombFriction::Cohesion::none))
    specs.push_back(std::move(s));
  specs.push_back(boolean("avoid_granular_ratcheting", true,
                          "relative velocity as Ig2_Sphere_Sphere_ScGeom.avoidGranularRatcheting (YADE's default True)"));
  return specs;
}

YadeCundallStrackKernel::Step YadeCundallStrackKernel::prepare(const Scene& scene, double friction_override) const {
  return {scene.dt, friction_.in_force(friction_override)};
}

}  // namespace clump2d
