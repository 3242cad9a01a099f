#include "plugin/coulomb_friction.hpp"

namespace clump2d {

namespace {
// wall_mu's default, in one place: the law's own mu (the help text prints it, `clump2d help LAW`).
constexpr const char* kWallMuAbsent = "mu";
}  // namespace

CoulombFriction::CoulombFriction(const ParamValues& p, Cohesion cohesion)
    : mu_(p.number("mu")),
      wall_mu_(p.given("wall_mu") ? p.number("wall_mu") : p.number(kWallMuAbsent)),
      cohesion_(cohesion == Cohesion::optional && p.given("cohesion") ? p.number("cohesion") : 0.0),
      cohesive_(cohesion == Cohesion::optional && p.given("cohesion")) {}

std::vector<ParamSpec> CoulombFriction::param_specs(const std::string& mu_doc, Cohesion cohesion) {
  std::vector<ParamSpec> specs{
      number("mu", "-", std::nullopt, 0.0, 100.0, mu_doc + "; a protocol stage's friction replaces it"),
      optional_number("wall_mu", "-", 0.0, 100.0,
                      "element-wall friction coefficient; a protocol stage's friction does not replace it"),
  };
  specs.back().absent_means = kWallMuAbsent;
  if (cohesion == Cohesion::optional)
    specs.push_back(optional_number("cohesion", "N/m (per m of thickness)", 0.0, 1e300,
                                    "tensile strength of a formed contact and cohesive part of the shear limit "
                                    "|Fs| <= mu Fn + cohesion (absent = no cohesion)"));
  return specs;
}

}  // namespace clump2d
