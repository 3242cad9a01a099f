#include "protocols/shear_stage.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace clump2d {

std::string lateral_stress_reason(double mean_rel_error, double max_rel_error) {
  if (!(mean_rel_error > kLateralStressTolerance)) return {};
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "stage shear did not hold the lateral stress: mean |s_lateral/sigma0 - 1| = %.1f %% (max %.0f %%) "
                "against a tolerance of %.0f %%: not a constant-sigma3 test",
                100.0 * mean_rel_error, 100.0 * max_rel_error, 100.0 * kLateralStressTolerance);
  return buf;
}

void LateralStressError::add(double err, double eps_a) {
  max = std::max(max, err);
  if (eps_a >= 0.01) max_settled = std::max(max_settled, err);
  sum += err;
  sum_sq += err * err;
  ++n;
}

ShearStage::ShearStage(const ParamValues& p, double lateral_max_rate)
    : shear_rate_(p.number("shear_rate")), shear_strain_(p.number("shear_strain")), max_rate_(lateral_max_rate) {
  mu = p.given("shear_mu") ? p.number("shear_mu") : -1.0;
}

void ShearStage::enter(BiaxialSequence& seq, Scene& scene) {
  // Strains of the test count from here: eps_a and eps_v in series.csv and the summary.
  const Vec2 size = seq.boundary->domain(scene);
  seq.strain_reference = size;
  start_solid_fraction = seq.boundary->solid_fraction(scene, size.x * size.y);
  seq.servos.y.reset();
  seq.servos.x.set_max_rate(max_rate_);
  lateral = LateralStressError{};
}

double ShearStage::axial_strain(const BiaxialSequence& seq, const StepReading& r) {
  const Vec2 ref = seq.strain_reference;
  return ref.y > 0.0 ? -std::log(r.size.y / ref.y) : 0.0;
}

void ShearStage::end_shear(BiaxialSequence& seq, Scene& scene, const StepReading& r, const char* reason,
                           const char* stop_reason) {
  seq.finish(scene, r.s.mean(), r.area, reason, "");
  scene.stop_requested = true;
  scene.stop_reason = stop_reason;
}

void ShearStage::check(BiaxialSequence& seq, Scene& scene, const StepReading& r) {
  const double eps_a = axial_strain(seq, r);
  seq.note_progress("eps_a", eps_a, shear_strain_, 0.0);
  if (eps_a >= shear_strain_ && !scene.stop_requested)
    end_shear(seq, scene, r, "axial strain reached shear_strain", "biaxial_protocol: eps_a reached shear_strain");
  // Servo error of the lateral stress (the quantity the servo holds), per step.
  if (seq.stage_steps > 0) lateral.add(std::fabs(r.s.xx / seq.sigma0 - 1.0), eps_a);
}

double ShearStage::lateral_servo_rate(BiaxialSequence& seq, Scene& scene, const StepReading& r) {
  // No consolidation in this run (start_stage = shear, --from a state that does not carry the
  // protocol's): the servo starts from the stress of that state (the circular cascade's outer loop).
  if (seq.stage_steps == 0 && seq.records[kConsolidate].start_step < 0)
    seq.boundary->start_servo_from(scene, r.s, seq.sigma0);
  return seq.boundary->servo_rates(scene, seq.servos, seq.sigma0, r.s, ServoAxes{true, false}).x;
}

Vec2 ShearStage::rates(BiaxialSequence& seq, Scene& scene, const StepReading& r) {
  return {lateral_servo_rate(seq, scene, r), shear_rate_};
}

void ShearStage::add_invalid_reasons(std::vector<std::string>& out) const {
  if (lateral.n == 0) return;
  const std::string why = lateral_stress_reason(lateral.mean(), lateral.max);
  if (!why.empty()) out.push_back(why);
}

}  // namespace clump2d
