// Shear path "constant_volume" (the undrained analogue of a dry granular test): the axial strain
// at shear_rate as in the monotonic path, while the lateral strain rate is set each step so that
// the cell's or box's area stays at its value at the start of shear. The lateral stress is free: the
// result is the stress path, p and q from the boundary's stress (Love in the cell, the walls' force
// in a box unless wall_stress = "love"), reported in summary.json `constant_volume`. Valid while
// max |A/A0 - 1| <= constant_volume_tolerance. Not for the circular specimen (refused at setup).
#pragma once

#include "protocols/shear_stage.hpp"

namespace clump2d {

class ConstantVolumeShear final : public ShearStage {
 public:
  static std::vector<ParamSpec> keys();
  static std::unique_ptr<ShearStage> make(const ParamValues& p, double lateral_max_rate);

  ConstantVolumeShear(const ParamValues& p, double lateral_max_rate);
  void setup(const Scene& scene, const BiaxialSequence& seq, int start_stage) override;
  void enter(BiaxialSequence& seq, Scene& scene) override;
  void check(BiaxialSequence& seq, Scene& scene, const StepReading& r) override;
  bool servo_controlled() const override { return false; }
  Vec2 rates(BiaxialSequence& seq, Scene& scene, const StepReading& r) override;
  void save(StateWriter& w) const override;
  void load(StateReader& r) override;
  void summarize(nlohmann::ordered_json& j) const override;
  void add_invalid_reasons(std::vector<std::string>& out) const override;

  double area_deviation() const { return area_max_dev_; }  // max |A/A0 - 1| so far
  double tolerance() const { return tolerance_; }

 private:
  double tolerance_;
  // State (checkpointed): the area held (m^2), the largest relative deviation from it, and the
  // stress path's start and last point (Pa; sin phi = q/p) and its largest mobilised sin phi.
  double area0_ = 0.0, area_max_dev_ = 0.0;
  double p_start_ = 0.0, p_ = 0.0, q_ = 0.0, sin_phi_ = 0.0, sin_phi_max_ = 0.0;
  long long points_ = 0;
};

}  // namespace clump2d
