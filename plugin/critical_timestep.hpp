// critical_timestep: sets dt = safety * dt_crit, with dt_crit from a rigorous bound on the highest
// frequency of the linearised contact network, counting translation AND clump rotation.
//
// For each contact and direction d (n with kn, t with ks) the relative displacement is J u with
// J = [-d, -(arm_a x d) | d, (arm_b x d)] over the two grains' (x, y, theta). The stiffness matrix is
// K = sum k J^T J. The squared frequencies are the eigenvalues of M^-1/2 K M^-1/2, each below the
// largest absolute row sum (Gershgorin). With J scaled by 1/sqrt(m) (translation) or 1/sqrt(I)
// (rotation), the row of grain i, DOF q gets k |J_iq| (|J_a|_1 + |J_b|_1) from each contact; the
// lever arms of elements far from the centroid enter through |arm x d|, which is what makes
// elongated clumps rotation-limited. Exact for one disc on a wall (kn/m) and two equal discs (2kn/m). Central differences are stable for
// dt < 2 / omega_max, so dt_crit = 2 / sqrt(max row sum).
// rolling_resistance's moment spring (kr = kr_factor ks R^2 on the relative spin, J = [-1 | +1] on
// the two thetas) adds kr / sqrt(I_i) (1/sqrt(I_a) + 1/sqrt(I_b)) to each rotation row; at large
// kr_factor it, not the contact springs, sets dt. Without a moment spring the rows are unchanged.
// Before contacts exist, each element is assumed to carry `contacts_per_element` contacts in the
// worst direction for every DOF (with an identical element of an identical grain: R = r / 2).
// YADE: GlobalStiffnessTimeStepper (which ignores clump lever arms); LIGGGHTS: none (fix check/timestep/gran warns only).
#pragma once

#include "core/engine.hpp"

namespace clump2d {

struct Scene;

// dt_crit (s) for the scene's current contacts (or the assumed ones when `assume_contacts` > 0 and
// a grain has none), with the listed laws' kn, ks.
double critical_timestep(const Scene& scene, double assume_contacts);

class CriticalTimestep final : public Engine {
 public:
  explicit CriticalTimestep(ParamValues p);
  static std::vector<ParamSpec> param_specs();
  const char* type() const override { return "critical_timestep"; }
  void setup(Scene& scene) override;
  void step(Scene& scene) override;
  // The timestep it last set (and the stiffness it was set for): a resumed run, or one --from a
  // state with the same engine, keeps it until the next recomputation, as the run that wrote it.
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;
  bool continues_from_state() const override { return true; }

 private:
  double safety_, assume_;
  long long interval_;
  double dt_set_ = 0.0;              // s, the last value given to scene.dt
  double kn_set_ = 0.0, ks_set_ = 0.0;  // N/m^2, the stiffness it was computed with
  bool restored_ = false;
};

}  // namespace clump2d
