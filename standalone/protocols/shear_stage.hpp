// Stage shear, the monotonic path (shear_path = "monotonic"): the lateral (x) stress held at sigma0
// by the servo, axial (y) compression at shear_rate (1/s) until eps_a = shear_strain; strains count
// from the start of shear. The base of the other shear paths (shear_paths.hpp), which keep its
// start (strain reference, servos) and change the axial and lateral driving and the end.
#pragma once

#include <string>

#include "core/params.hpp"
#include "protocols/biaxial_stage.hpp"

namespace clump2d {

// A shear is a constant-sigma3 test only while the lateral stress is held: a mean |s_lateral/sigma0 - 1|
// over the shear stage above this is another test (docs/shape_study.md: every periodic run < 0.1 %, a
// circular servo in a bang-bang cycle 26-47 %). A stated round number.
constexpr double kLateralStressTolerance = 0.10;

// Why a shear whose lateral stress deviated by mean_rel_error on average (max_rel_error at most, both
// |s_lateral/sigma0 - 1|) is not a constant-sigma3 result, one sentence for invalid_reasons; empty
// within the tolerance. The native protocol's check; the YADE and LIGGGHTS drivers call it through
// the Python module.
std::string lateral_stress_reason(double mean_rel_error, double max_rel_error);

// The lateral servo's error |s_xx/sigma0 - 1| over the shear steps (checkpointed).
struct LateralStressError {
  double max = 0.0, max_settled = 0.0, sum = 0.0, sum_sq = 0.0;  // max_settled: after eps_a = 1 %
  long long n = 0;
  void add(double err, double eps_a);
  double mean() const { return n > 0 ? sum / static_cast<double>(n) : 0.0; }
};

class ShearStage : public BiaxialStage {
 public:
  ShearStage(const ParamValues& p, double lateral_max_rate);
  void enter(BiaxialSequence& seq, Scene& scene) override;
  void check(BiaxialSequence& seq, Scene& scene, const StepReading& r) override;
  bool servo_controlled() const override { return true; }
  Vec2 rates(BiaxialSequence& seq, Scene& scene, const StepReading& r) override;
  void add_invalid_reasons(std::vector<std::string>& out) const override;

  double lateral_max_rate() const { return max_rate_; }  // 1/s
  LateralStressError lateral;
  double start_solid_fraction = 0.0;

 protected:
  // -ln(H/H0) from the start of shear (0 before a reference exists).
  static double axial_strain(const BiaxialSequence& seq, const StepReading& r);
  // Ends the shear (and the run) after this step, its criterion met.
  static void end_shear(BiaxialSequence& seq, Scene& scene, const StepReading& r, const char* reason,
                        const char* stop_reason);
  // The lateral servo's rate toward sigma0 (the circular cascade too).
  static double lateral_servo_rate(BiaxialSequence& seq, Scene& scene, const StepReading& r);
  double shear_rate_, shear_strain_, max_rate_;
};

}  // namespace clump2d
