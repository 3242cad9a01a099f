// Stage consolidate: both axes servo-controlled to the isotropic stress sigma0 (Pa) until both
// |sigma_ii/sigma0 - 1| <= consolidate_tolerance and the unbalanced ratio <= consolidate_unbalanced
// on consolidate_hold consecutive checks (or consolidate_steps, a failure).
#pragma once

#include "core/params.hpp"
#include "protocols/biaxial_stage.hpp"

namespace clump2d {

class ConsolidateStage final : public BiaxialStage {
 public:
  explicit ConsolidateStage(const ParamValues& p);
  void enter(BiaxialSequence& seq, Scene& scene) override;
  void check(BiaxialSequence& seq, Scene& scene, const StepReading& r) override;
  bool servo_controlled() const override { return true; }
  Vec2 rates(BiaxialSequence& seq, Scene& scene, const StepReading& r) override;
  double max_rate() const { return max_rate_; }  // 1/s, the servo's limit in this stage

 private:
  double tolerance_, unbalanced_;
  long long steps_, hold_;
  double max_rate_;
};

}  // namespace clump2d
