// Shear path "cyclic": strain-controlled axial cycles around the consolidated state at constant
// lateral stress. The axial strain (log, from the start of shear) runs at shear_rate from 0 to
// +cyclic_amplitude (compression), to -cyclic_amplitude, and back to 0: one cycle; the stage ends
// after cyclic_cycles. The lateral servo holds sigma0 as in the monotonic path, with the same
// validity criterion (lateral_stress_reason). summary.json `cyclic` lists the state at each
// reversal and at the end (eps_a, q = (s_yy - s_xx)/2 signed, eps_v).
#pragma once

#include <vector>

#include "protocols/shear_stage.hpp"

namespace clump2d {

class CyclicShear final : public ShearStage {
 public:
  static std::vector<ParamSpec> keys();
  static std::unique_ptr<ShearStage> make(const ParamValues& p, double lateral_max_rate);

  CyclicShear(const ParamValues& p, double lateral_max_rate);
  void setup(const Scene& scene, const BiaxialSequence& seq, int start_stage) override;
  void enter(BiaxialSequence& seq, Scene& scene) override;
  void check(BiaxialSequence& seq, Scene& scene, const StepReading& r) override;
  Vec2 rates(BiaxialSequence& seq, Scene& scene, const StepReading& r) override;
  void save(StateWriter& w) const override;
  void load(StateReader& r) override;
  void summarize(nlohmann::ordered_json& j) const override;

  struct Point {
    double eps_a = 0.0, q = 0.0, eps_v = 0.0;  // -, Pa (signed: axial minus lateral), - (dilation positive)
  };
  const std::vector<Point>& reversals() const { return points_; }
  int direction() const { return direction_; }

 private:
  double amplitude_;
  double cycles_;  // whole number >= 1 (checked at setup)
  // State (checkpointed): +1 compressing, -1 extending; the area at the start (m^2); the reversals.
  int direction_ = 1;
  double area0_ = 0.0;
  std::vector<Point> points_;
};

}  // namespace clump2d
