// The periodic cell as a biaxial boundary: the rates set the cell's velocity gradient
// L = diag(-rate_x, -rate_y); the leapfrog moves every grain affinely and the cell with it. The
// stress is the Love stress of the cell.
#pragma once

#include "protocols/biaxial_boundary.hpp"

namespace clump2d {

class PeriodicCellBoundary final : public BiaxialBoundary {
 public:
  explicit PeriodicCellBoundary(bool kinetic) : kinetic_(kinetic) {}
  const char* name() const override { return "periodic"; }
  void setup(Scene& scene, bool fresh, bool after_compaction) override;
  Vec2 domain(const Scene& scene) const override { return biaxial_domain(scene, box_); }
  double area(const Scene& scene) const override;  // |det h|
  Stress2 controlled_stress(const Scene& scene, double area, Vec2 rates) const override;
  void apply(Scene& scene, Vec2 rates) override;
  Vec2 servo_stiffness(const Scene& scene) override { return clump2d::servo_stiffness(scene, box_, true); }

 private:
  bool kinetic_;
  WallBox box_;  // none: the domain is the cell's
};

}  // namespace clump2d
