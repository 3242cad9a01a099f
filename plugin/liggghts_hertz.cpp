#include "plugin/liggghts_hertz.hpp"

#include <algorithm>

#include "core/scene.hpp"

namespace clump2d {

LiggghtsHertzKernel::LiggghtsHertzKernel(const ParamValues& p)
    : y_star_(1.0 / (2.0 * (1.0 - p.number("poisson") * p.number("poisson")) / p.number("young"))),
      g_star_(1.0 / (4.0 * (2.0 - p.number("poisson")) * (1.0 + p.number("poisson")) / p.number("young"))),
      beta_(std::log(p.number("restitution")) / std::sqrt(std::log(p.number("restitution")) * std::log(p.number("restitution")) + M_PI * M_PI)),
      friction_(p, CoulombFriction::Cohesion::none),
      reference_overlap_(p.number("reference_overlap")),
      affine_velocity_(p.boolean("affine_velocity")) {}

std::vector<ParamSpec> LiggghtsHertzKernel::param_specs() {
  std::vector<ParamSpec> specs{
      positive("young", "Pa", std::nullopt, "Young's modulus Y (LIGGGHTS youngsModulus x thickness)"),
      number("poisson", "-", 0.25, 0.0, 0.49, "Poisson's ratio (LIGGGHTS poissonsRatio)"),
      number("restitution", "-", 1.0, 1e-6, 1.0, "coefficient of restitution e (LIGGGHTS coefficientRestitution; 1: no damping)"),
  };
  for (ParamSpec& s :
       CoulombFriction::param_specs("friction coefficient (LIGGGHTS coefficientFriction)", CoulombFriction::Cohesion::none))
    specs.push_back(std::move(s));
  specs.push_back(number("reference_overlap", "-", 0.01, 1e-6, 0.5,
                         "overlap / radius at which the tangent stiffness of the largest elements sets the critical "
                         "timestep and the servo's stiffness estimate"));
  specs.push_back(boolean("affine_velocity", false,
                          "add the periodic cell's affine field L*branch to the contact velocity (LIGGGHTS' fix deform "
                          "remap x does not)"));
  return specs;
}

void LiggghtsHertzKernel::setup(const Scene& scene) {
  const auto& r = scene.elements.radius;
  const double r_max = r.empty() ? 0.0 : *std::max_element(r.begin(), r.end());
  const double sqrtval = std::sqrt(0.5 * r_max * reference_overlap_ * r_max);
  // dFn/d(delta) = 3/2 kn for kn = 4/3 Y* sqrt(R delta).
  kn_ref_ = 1.5 * (4.0 / 3.0) * y_star_ / scene.thickness * sqrtval;
  kt_ref_ = 8.0 * g_star_ / scene.thickness * sqrtval;
}

LiggghtsHertzKernel::Step LiggghtsHertzKernel::prepare(const Scene& scene, double friction_override) const {
  return {scene.dt, friction_.in_force(friction_override), scene.cell.periodic && !affine_velocity_, y_star_ / scene.thickness, g_star_ / scene.thickness};
}

}  // namespace clump2d
