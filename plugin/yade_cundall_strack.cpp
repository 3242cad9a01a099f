#include "plugin/yade_cundall_strack.hpp"

#include "core/scene.hpp"

namespace clump2d {

YadeCundallStrackKernel::YadeCundallStrackKernel(const ParamValues& p)
    : kn_(p.number("kn")),
      ks_(p.number("ks")),
      mu_(p.number("mu")),
      wall_mu_(p.given("wall_mu") ? p.number("wall_mu") : p.number("mu")),
      avoid_ratcheting_(p.boolean("avoid_granular_ratcheting")) {}

std::vector<ParamSpec> YadeCundallStrackKernel::param_specs() {
  return {
      positive("kn", "N/m^2 (N/m per m of thickness)", std::nullopt, "normal contact stiffness (YADE: kn * thickness)"),
      positive("ks", "N/m^2 (N/m per m of thickness)", std::nullopt,
               "tangential contact stiffness (YADE: ks * thickness)"),
      number("mu", "-", std::nullopt, 0.0, 100.0, "friction coefficient tan(frictionAngle)"),
      optional_number("wall_mu", "-", 0.0, 100.0, "element-wall friction coefficient (absent = mu)"),
      boolean("avoid_granular_ratcheting", true,
              "relative velocity as Ig2_Sphere_Sphere_ScGeom.avoidGranularRatcheting (YADE's default True)"),
  };
}

YadeCundallStrackKernel::Step YadeCundallStrackKernel::prepare(const Scene& scene, double friction_override) const {
  // A protocol stage may override friction (e.g. low-friction compaction), as for linear_spring.
  const bool over = friction_override >= 0.0;
  return {scene.dt, over ? friction_override : mu_, over ? friction_override : wall_mu_};
}

}  // namespace clump2d
