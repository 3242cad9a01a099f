#include "protocols/consolidate_stage.hpp"

#include <cmath>
#include <cstdio>

namespace clump2d {

ConsolidateStage::ConsolidateStage(const ParamValues& p)
    : tolerance_(p.number("consolidate_tolerance")),
      unbalanced_(p.number("consolidate_unbalanced")),
      steps_(p.integer("consolidate_steps")),
      hold_(p.integer("consolidate_hold")),
      max_rate_(p.number("consolidate_max_rate")) {
  mu = p.given("consolidate_mu") ? p.number("consolidate_mu") : -1.0;
}

void ConsolidateStage::enter(BiaxialSequence& seq, Scene& /*scene*/) {
  seq.boundary->reset_servo();
  seq.servos.x.reset();
  seq.servos.y.reset();
  seq.servos.x.set_max_rate(max_rate_);
  seq.servos.y.set_max_rate(max_rate_);
}

void ConsolidateStage::check(BiaxialSequence& seq, Scene& scene, const StepReading& r) {
  const Stress2& s = r.s;
  const double sigma0 = seq.sigma0;
  seq.note_progress("mean stress (Pa)", s.mean(), sigma0, kFromFirstReading);
  if (r.check) {
    const bool ok = std::fabs(s.xx / sigma0 - 1.0) <= tolerance_ && std::fabs(s.yy / sigma0 - 1.0) <= tolerance_ &&
                    seq.last_unbalanced <= unbalanced_;
    seq.hold = ok ? seq.hold + 1 : 0;
    if (seq.hold >= hold_) seq.finish(scene, s.mean(), r.area, "sigma0 reached within tolerance", "");
  }
  if (!seq.ending() && seq.stage_steps >= steps_) {
    char why[320];
    std::snprintf(why, sizeof why, "stage consolidate hit its step cap (consolidate_steps = %lld) at sxx = %.4g Pa, "
                  "syy = %.4g Pa against sigma0 = %.4g Pa (tolerance %.3g), unbalanced ratio %.3g",
                  steps_, s.xx, s.yy, sigma0, tolerance_, seq.last_unbalanced);
    seq.finish(scene, s.mean(), r.area, "step cap (consolidate_steps) reached", why);
  }
}

Vec2 ConsolidateStage::rates(BiaxialSequence& seq, Scene& scene, const StepReading& r) {
  return seq.boundary->servo_rates(scene, seq.servos, seq.sigma0, r.s, ServoAxes{true, true});
}

}  // namespace clump2d
