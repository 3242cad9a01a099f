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
//   history     M (N m/m); a contact that was not touching at the last step starts from M = 0;
//               it turns sign with the pair
// Energy: elastic M^2 / (2 kr), the slip booked as friction dissipation. YADE: the moment law of
// Law2_ScGeom_MindlinPhys_Mindlin (includeMoment) differs (its kr is a given constant).
//
// Where it runs: inside the contact law's pass (plugin/contact_law.hpp), as the couple of the
// law's ContactForce, threaded with the law; this engine's own step does nothing. The couples are
// added to the grains after the law's forces and wall contacts, element pairs in pair order, then
// wall contacts (pair_loop.hpp, GrainCouple): the order of the separate pass this engine once
// ran, so the results did not change. List it after the contact law and before the integrator.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "core/engine.hpp"

#if defined(__GNUC__)
#define CLUMP2D_ROLLING_INLINE inline __attribute__((always_inline))
#else
#define CLUMP2D_ROLLING_INLINE inline
#endif

namespace clump2d {

// The moment spring of one pass: its constants and the kernel of one contact.
struct RollingMoment {
  double mu_r = 0.0, kr_factor = 0.0;
  double ks = 0.0;          // N/m per m: the law's tangential stiffness
  double dt = 0.0;          // s
  std::size_t offset = 0;   // the moment's slot in a contact's history row
  struct Result {
    double couple = 0.0;      // on b (on the element against a wall), N m/m: -M
    double elastic = 0.0;     // J/m
    double dissipated = 0.0;  // J/m
  };
  // One touching contact: h its history row, was_touching whether it touched at the last step,
  // w_rel the spin of b relative to a (1/s), reff R (m), fn the law's normal force (N/m).
  CLUMP2D_ROLLING_INLINE Result contact(double* h, bool was_touching, double w_rel, double reff, double fn) const {
    Result r;
    double& m = h[offset];
    if (!was_touching) m = 0.0;
    const double kr = kr_factor * ks * reff * reff;
    m += kr * w_rel * dt;
    const double cap = std::fabs(fn) * reff * mu_r;
    const double mag = std::fabs(m);
    if (mag > cap) {
      if (kr > 0.0) r.dissipated = cap * (mag - cap) / kr;
      m *= mag > 0.0 ? cap / mag : 0.0;
    }
    if (kr > 0.0) r.elastic = 0.5 * m * m / kr;
    r.couple = -m;
    return r;
  }
};

// A contact law that runs a rolling moment in its pass (every ContactLaw): rolling_resistance
// attaches itself at its setup to the nearest one listed before it.
class RollingHost {
 public:
  virtual void attach_rolling(const class RollingResistance* rolling) = 0;

 protected:
  ~RollingHost() = default;
};

class RollingResistance final : public Engine {
 public:
  explicit RollingResistance(ParamValues p);
  static std::vector<ParamSpec> param_specs();
  const char* type() const override { return "rolling_resistance"; }
  // The moment M (its pair turned round, it turns sign).
  std::vector<HistorySlot> history_slots() const override { return {{"moment", HistoryFlip::negate, "N m/m"}}; }
  void setup(Scene& scene) override;
  // The law's pass evaluates the moments (attach_rolling): nothing is left to do here.
  void step(Scene&) override {}
  // The constants of this step's moment spring (read by the host law once per pass).
  RollingMoment moment(const Scene& scene) const { return {mu_r_, kr_factor_, ks_, scene.dt, history_offset_}; }

 private:
  double mu_r_, kr_factor_;
  double ks_ = 0.0;  // N/m per m: the law's tangential stiffness (setup)
};

}  // namespace clump2d
