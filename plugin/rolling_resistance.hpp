// rolling_resistance: a rolling moment at every touching contact, composed with whichever contact
// law is listed before it (it reads the law's normal force and contact state, and keeps its own
// history). The model is LIGGGHTS' rolling_friction epsd2 (src/rolling_model_epsd2.h), term by
// term, so that validation/liggghts cross-checks it:
//   rate        w_rel = w_b - w_a (spins about z; in 2-D the whole relative spin is "rolling")
//   spring      M = M_old + kr w_rel dt,  kr = kr_factor * ks * R^2, ks the law's tangential
//               stiffness (N/m per m; a nonlinear law's reference value), R = r_a r_b / (r_a + r_b)
//               (a wall: R = r); LIGGGHTS' epsd2: kr = kt R^2, kr_factor = 1
//   cap         |M| <= mu_r R |Fn| (Fn the law's normal force this step); beyond it M is scaled
//               onto the cap and the slip dissipates |M| (|M_trial| - |M|) / kr
//   moment      -M on element b's grain, +M on a's (a pure couple: no force, no virial); against a
//               wall -M on the element's grain (the wall's spin is 0)
//   history     M (N m/m), back to 0 when the contact ends; it turns sign with the pair
// Energy: elastic M^2 / (2 kr), the slip booked as friction dissipation. YADE: the moment law of
// Law2_ScGeom_MindlinPhys_Mindlin (includeMoment) differs (its kr is a given constant).
// The pass is sequential over Scene::touching_pairs (in (a, b) order: the same sums on any thread
// count); list it after the contact law and before the integrator.
#pragma once

#include <vector>

#include "core/engine.hpp"

namespace clump2d {

class RollingResistance final : public Engine {
 public:
  explicit RollingResistance(ParamValues p);
  static std::vector<ParamSpec> param_specs();
  const char* type() const override { return "rolling_resistance"; }
  // The moment M, and the step it was last evaluated at: a contact not evaluated at the step
  // before is new (it ended in between) and starts from M = 0, with no scan of the pairs apart.
  std::vector<HistorySlot> history_slots() const override {
    return {{"moment", HistoryFlip::negate, "N m/m"}, {"step", HistoryFlip::keep, "-"}};
  }
  void setup(Scene& scene) override;
  void step(Scene& scene) override;

 private:
  double mu_r_, kr_factor_;
  double ks_ = 0.0;  // N/m per m: the law's tangential stiffness (setup)
};

}  // namespace clump2d
