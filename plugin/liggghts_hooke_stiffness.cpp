#include "plugin/liggghts_hooke_stiffness.hpp"

#include <algorithm>
#include <cmath>

#include "core/scene.hpp"

namespace clump2d {

LiggghtsHookeStiffnessKernel::LiggghtsHookeStiffnessKernel(const ParamValues& p)
    : kn_(p.number("kn")),
      kt_(p.number("kt")),
      gamma_n_(p.number("gamma_n")),
      friction_(p, CoulombFriction::Cohesion::none),
      limit_force_(p.boolean("limit_force")),
      affine_velocity_(p.boolean("affine_velocity")) {}

std::vector<ParamSpec> LiggghtsHookeStiffnessKernel::param_specs() {
  std::vector<ParamSpec> specs{
      positive("kn", "N/m^2 (N/m per m of thickness)", std::nullopt, "normal stiffness (LIGGGHTS property/global kn)"),
      positive("kt", "N/m^2 (N/m per m of thickness)", std::nullopt, "tangential stiffness (LIGGGHTS property/global kt)"),
      number("gamma_n", "1/s", 0.0, 0.0, 1e300,
             "normal damping per unit effective mass (LIGGGHTS property/global gamman, absolute_damping off)"),
  };
  for (ParamSpec& s :
       CoulombFriction::param_specs("friction coefficient (LIGGGHTS coefficientFriction)", CoulombFriction::Cohesion::none))
    specs.push_back(std::move(s));
  specs.push_back(boolean("limit_force", true, "clip an attractive total normal force to zero (LIGGGHTS limitForce on)"));
  specs.push_back(boolean("affine_velocity", false,
                          "add the periodic cell's affine field L*branch to the contact velocity (LIGGGHTS' fix deform "
                          "remap x does not)"));
  return specs;
}

LiggghtsHookeStiffnessKernel::Step LiggghtsHookeStiffnessKernel::prepare(const Scene& scene, double friction_override) const {
  return {scene.dt, friction_.in_force(friction_override), scene.cell.periodic && !affine_velocity_};
}

}  // namespace clump2d
