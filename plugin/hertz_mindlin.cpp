#include "plugin/hertz_mindlin.hpp"

#include <algorithm>

#include "core/scene.hpp"

namespace clump2d {

HertzMindlinKernel::HertzMindlinKernel(const ParamValues& p)
    : e_star_(p.number("young") / (2.0 * (1.0 - p.number("poisson") * p.number("poisson")))),
      g_(p.number("young") / (2.0 * (1.0 + p.number("poisson")))),
      nu_(p.number("poisson")),
      friction_(p, CoulombFriction::Cohesion::none),
      reference_overlap_(p.number("reference_overlap")),
      avoid_ratcheting_(p.boolean("avoid_granular_ratcheting")) {}

std::vector<ParamSpec> HertzMindlinKernel::param_specs() {
  std::vector<ParamSpec> specs{
      positive("young", "Pa", std::nullopt, "Young's modulus E of the grains' material (YADE FrictMat.young)"),
      number("poisson", "-", 0.25, 0.0, 0.49, "Poisson's ratio nu (YADE FrictMat.poisson)"),
  };
  for (ParamSpec& s : CoulombFriction::param_specs("friction coefficient tan(frictionAngle)", CoulombFriction::Cohesion::none))
    specs.push_back(std::move(s));
  specs.push_back(number("reference_overlap", "-", 0.01, 1e-6, 0.5,
                         "overlap / radius at which the tangent stiffness of the largest elements sets the critical "
                         "timestep and the servo's stiffness estimate (a run's max_overlap_ratio column shows the "
                         "overlaps reached)"));
  specs.push_back(boolean("avoid_granular_ratcheting", true,
                          "relative velocity as Law2_ScGeom_MindlinPhys_Mindlin.preventGranularRatcheting (YADE's "
                          "default True)"));
  return specs;
}

void HertzMindlinKernel::setup(const Scene& scene) {
  const auto& r = scene.elements.radius;
  const double r_max = r.empty() ? 0.0 : *std::max_element(r.begin(), r.end());
  const double delta = reference_overlap_ * r_max;
  const Hertz hz = hertz(0.5 * r_max, delta, 1.0 / scene.thickness);
  // dFn/d(delta) = 3/2 Fn / delta.
  kn_ref_ = delta > 0.0 ? 1.5 * hz.fn / delta : 0.0;
  ks_ref_ = hz.ks;
}

HertzMindlinKernel::Step HertzMindlinKernel::prepare(const Scene& scene, double friction_override) const {
  return {scene.dt, friction_.in_force(friction_override), 1.0 / scene.thickness};
}

}  // namespace clump2d
