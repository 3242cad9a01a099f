// Stage equilibrate: zero strain rate until the unbalanced-force ratio falls below
// equilibrate_unbalanced on a load-bearing network (or equilibrate_steps, the criterion when the
// ratio is 0).
#pragma once

#include "core/params.hpp"
#include "protocols/biaxial_stage.hpp"

namespace clump2d {

class EquilibrateStage final : public BiaxialStage {
 public:
  explicit EquilibrateStage(const ParamValues& p);
  void check(BiaxialSequence& seq, Scene& scene, const StepReading& r) override;
  Vec2 rates(BiaxialSequence&, Scene&, const StepReading&) override { return {0.0, 0.0}; }

 private:
  double unbalanced_;
  long long steps_;
  bool allow_unjammed_;  // may end unjammed (coordination below 1) without invalidating the run
};

}  // namespace clump2d
