// Stage compact: isotropic strain-controlled compaction at compact_rate (1/s) until compact_steps
// steps, a mean stress compact_p (Pa), a solid fraction compact_solid_fraction, or (the equal-volume
// preparation) the cell or box area compact_volume, slowed by the mean stress and landed on exactly.
#pragma once

#include "core/params.hpp"
#include "protocols/biaxial_stage.hpp"

namespace clump2d {

class CompactStage final : public BiaxialStage {
 public:
  explicit CompactStage(const ParamValues& p);
  void setup(const Scene& scene, const BiaxialSequence& seq, int start_stage) override;
  void check(BiaxialSequence& seq, Scene& scene, const StepReading& r) override;
  Vec2 rates(BiaxialSequence& seq, Scene& scene, const StepReading& r) override;
  double solids_area() const { return solids_area_; }  // m^2, the grains' total (rigid clumps)

 private:
  // The strain rate (1/s) towards compact_volume: slowed by the mean stress, cut on the landing step.
  double volume_approach_rate(double area, double p, double dt) const;
  // The criterion with compact_volume: landed on it, jammed at compact_p_max, or capped.
  void check_volume(BiaxialSequence& seq, Scene& scene, double p, double area);
  static constexpr double kVolumeLandingTolerance = 1e-9;  // relative; the test asks 1e-6 across series

  bool p_max_given_;
  double rate_, p_, sf_, volume_, p_max_;
  long long steps_;
  double solids_area_ = 0.0;
  double p_now_ = 0.0;  // Pa, the mean stress read this step (not state: read again each step)
};

}  // namespace clump2d
