#include "protocols/equilibrate_stage.hpp"

#include <cstdio>
#include <vector>

#include "protocols/observables.hpp"

namespace clump2d {

static_assert(kMinLoadBearingCoordination == 1.0, "stage 2's end reason names it: 'coordination below 1'");

EquilibrateStage::EquilibrateStage(const ParamValues& p)
    : unbalanced_(p.number("equilibrate_unbalanced")),
      steps_(p.integer("equilibrate_steps")),
      allow_unjammed_(p.boolean("allow_unjammed_equilibrium")) {
  mu = p.given("equilibrate_mu") ? p.number("equilibrate_mu") : -1.0;
}

void EquilibrateStage::check(BiaxialSequence& seq, Scene& scene, const StepReading& r) {
  const double ratio = seq.last_unbalanced;
  if (unbalanced_ > 0.0 && r.check) seq.note_progress("unbalanced ratio", ratio, unbalanced_, kFromFirstReading, true);
  else if (!(unbalanced_ > 0.0))
    seq.note_progress("step", static_cast<double>(seq.stage_steps), static_cast<double>(steps_), 0.0);
  char why[320];
  // A small ratio is an equilibrium only on a load-bearing network; without one (a gas, no contact)
  // the packing came apart at zero strain rate.
  if (r.check && unbalanced_ > 0.0 && ratio <= unbalanced_) {
    std::vector<long long> scratch;  // once per run: stage 2 ends here
    const double z = load_bearing_coordination(scene, scratch);
    const bool jammed = z >= kMinLoadBearingCoordination;
    if (!jammed)
      std::snprintf(why, sizeof why, "stage equilibrate ended unjammed (coordination %.3g < %g contact per grain, walls "
                    "included: a gas whose free grains carry no force, not an equilibrium); set "
                    "allow_unjammed_equilibrium = true if stage 3 is meant to close the packing again", z,
                    kMinLoadBearingCoordination);
    seq.finish(scene, r.s.mean(), r.area, jammed ? "unbalanced ratio below tolerance" : "unjammed at zero strain rate "
               "(coordination below 1)", jammed || allow_unjammed_ ? "" : why);
  } else if (seq.stage_steps >= steps_) {
    // equilibrate_unbalanced = 0 asks for a relaxation of equilibrate_steps: the count is the
    // criterion then, and reaching it is no failure (nor a claim of equilibrium: no network test).
    std::snprintf(why, sizeof why, "stage equilibrate hit its step cap (equilibrate_steps = %lld) at unbalanced ratio "
                  "%.3g > %.3g", steps_, ratio, unbalanced_);
    seq.finish(scene, r.s.mean(), r.area, "step cap (equilibrate_steps) reached", unbalanced_ > 0.0 ? why : "");
  }
}

}  // namespace clump2d
