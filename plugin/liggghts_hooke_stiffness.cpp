#include "plugin/liggghts_hooke_stiffness.hpp"

#include <algorithm>
#include <cmath>

#include "core/scene.hpp"

namespace clump2d {

LiggghtsHookeStiffnessKernel::LiggghtsHookeStiffnessKernel(const ParamValues& p)
    : kn_(p.number("kn")),
      kt_(p.number("kt")),
      gamma_n_(p.number("gamma_n")),
      mu_(p.number("mu")),
      wall_mu_(p.given("wall_mu") ? p.number("wall_mu") : p.number("mu")),
      limit_force_(p.boolean("limit_force")),
      affine_velocity_(p.boolean("affine_velocity")) {}

std::vector<ParamSpec> LiggghtsHookeStiffnessKernel::param_specs() {
  return {
      positive("kn", "N/m^2 (N/m per m of thickness)", std::nullopt, "normal stiffness (LIGGGHTS property/global kn)"),
      positive("kt", "N/m^2 (N/m per m of thickness)", std::nullopt, "tangential stiffness (LIGGGHTS property/global kt)"),
      number("gamma_n", "1/s", 0.0, 0.0, 1e300,
             "normal damping per unit effective mass (LIGGGHTS property/global gamman, absolute_damping off)"),
      number("mu", "-", std::nullopt, 0.0, 100.0, "friction coefficient (LIGGGHTS coefficientFriction)"),
      optional_number("wall_mu", "-", 0.0, 100.0, "element-wall friction coefficient (absent = mu)"),
      boolean("limit_force", true, "clip an attractive total normal force to zero (LIGGGHTS limitForce on)"),
      boolean("affine_velocity", false,
              "add the periodic cell's affine field L*branch to the contact velocity (LIGGGHTS' fix deform remap x "
              "does not)"),
  };
}

LiggghtsHookeStiffnessKernel::Step LiggghtsHookeStiffnessKernel::prepare(const Scene& scene, double friction_override) const {
  const bool over = friction_override >= 0.0;
  return {scene.dt, over ? friction_override : mu_, over ? friction_override : wall_mu_,
          scene.cell.periodic && !affine_velocity_};
}

}  // namespace clump2d
