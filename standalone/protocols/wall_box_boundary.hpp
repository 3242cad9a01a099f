// The box of four walls left/right/bottom/top as a biaxial boundary: each pair moves symmetrically
// at rate * size / 2 (closed around the grains when the scene gives no walls). The servo reads the
// wall force per unit length (mean of the pair), or the box's Love stress with wall_stress = "love".
#pragma once

#include "protocols/biaxial_boundary.hpp"

namespace clump2d {

class WallBoxBoundary final : public BiaxialBoundary {
 public:
  WallBoxBoundary(bool kinetic, bool love_in_box) : kinetic_(kinetic), wall_control_(!love_in_box) {}
  const char* name() const override { return "walls"; }
  void setup(Scene& scene, bool fresh, bool after_compaction) override;
  Vec2 domain(const Scene& scene) const override { return biaxial_domain(scene, box_); }
  Stress2 controlled_stress(const Scene& scene, double area, Vec2 rates) const override;
  // The grains' mean Love stress, not the walls': a few grains hitting a wall would reach compact_p.
  double compaction_stress(const Scene& scene, double area, Vec2 rates) const override;
  void apply(Scene& scene, Vec2 rates) override;
  Vec2 servo_stiffness(const Scene& scene) override { return clump2d::servo_stiffness(scene, box_, false); }

 private:
  void close_around_grains(Scene& scene);
  bool kinetic_;
  bool wall_control_;  // servo on the wall stress (true) or on the Love stress
  WallBox box_;
};

}  // namespace clump2d
