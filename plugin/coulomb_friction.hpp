// coulomb_friction: the Coulomb limit with optional cohesion that every contact law uses,
// |Fs| <= mu N + c (N the law's normal measure, N/m; c the cohesion, N/m), with the one source of
// the friction parameters (mu, wall_mu, cohesion), their defaults and their help texts.
//
// Which coefficient is in force (docs/scene-format.md, "Friction"):
//   element pairs          mu, or the coefficient a protocol stage sets (ContactModel::override_friction,
//                          e.g. biaxial_protocol compact_mu = 0 for a frictionless compaction);
//   element-wall contacts  wall_mu, always: a stage's override does not reach the walls.
//   wall_mu absent         the law's own mu (not the stage's).
// Why the walls keep wall_mu: the wall friction is a property of the boundary, which a stage of the
// test does not change; and it is what the reference engines' twin inputs do. The LIGGGHTS driver
// (validation/liggghts, setup b) writes coefficientFriction per type pair, grain-grain = the
// stage's friction, grain-wall = wall_mu; the YADE driver maps no walls. A stage that overrode the
// walls too made the native law and its LIGGGHTS twin two different tests of the same scene.
#pragma once

#include <string>
#include <vector>

#include "core/params.hpp"

#if defined(__GNUC__)
#define CLUMP2D_FRICTION_INLINE inline __attribute__((always_inline))
#else
#define CLUMP2D_FRICTION_INLINE inline
#endif

namespace clump2d {

// The coefficients in force in one pass (ContactLaw prepares them once per step).
struct FrictionInForce {
  double mu = 0.0;        // element pairs: the law's mu or the stage's override
  double wall_mu = 0.0;   // element-wall contacts: the law's wall_mu (never overridden)
  double cohesion = 0.0;  // N/m; 0 for a law without cohesion
  CLUMP2D_FRICTION_INLINE double coefficient(bool wall) const { return wall ? wall_mu : mu; }
  // |Fs| at which a contact with normal measure `normal` (N/m, >= 0: the law's max(Fn, 0) or
  // |Fn|) slides.
  CLUMP2D_FRICTION_INLINE double limit(double normal, bool wall) const { return coefficient(wall) * normal + cohesion; }
};

class CoulombFriction {
 public:
  // Whether the law offers the cohesion key (linear_spring); the others have c = 0.
  enum class Cohesion { none, optional };
  CoulombFriction(const ParamValues& p, Cohesion cohesion);
  // mu (required, documented as `mu_doc`), wall_mu, and cohesion when offered: the rows of a
  // law's parameter table.
  static std::vector<ParamSpec> param_specs(const std::string& mu_doc, Cohesion cohesion);
  // The coefficients this step: friction_override >= 0 replaces mu for element pairs alone.
  FrictionInForce in_force(double friction_override) const {
    return {friction_override >= 0.0 ? friction_override : mu_, wall_mu_, cohesion_};
  }
  bool cohesive() const { return cohesive_; }
  double mu() const { return mu_; }
  double wall_mu() const { return wall_mu_; }
  double cohesion() const { return cohesion_; }

 private:
  double mu_, wall_mu_, cohesion_;
  bool cohesive_;
};

}  // namespace clump2d
