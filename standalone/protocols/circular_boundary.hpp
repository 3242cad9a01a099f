// The circular specimen as a biaxial boundary (circular_specimen.hpp for the geometry and the
// stresses, circular_servo.hpp for the cascade servo): before its layer exists (compaction) a
// frictionless circle shrinking with the field constrains the grains that reach it; from stage 1
// on the outer layer of grains moves with v = L (x - c), L = diag(-rate_x, -rate_y). The stress is
// the Love average over the interior measurement circle.
#pragma once

#include <vector>

#include "protocols/biaxial_boundary.hpp"
#include "protocols/circular_servo.hpp"
#include "protocols/circular_specimen.hpp"

namespace clump2d {

class CircularBoundary final : public BiaxialBoundary {
 public:
  CircularBoundary(bool kinetic, double layer, double margin, double servo_time);
  const char* name() const override { return "circular"; }
  void setup(Scene& scene, bool fresh, bool after_compaction) override;
  bool strain_reference_at_setup() const override { return true; }
  bool has_volume() const override { return false; }
  Vec2 domain(const Scene& scene) const override;
  Stress2 controlled_stress(const Scene& scene, double area, Vec2 rates) const override;
  double solid_fraction(const Scene& scene, double area) const override;
  void apply(Scene& scene, Vec2 rates) override;
  void enter_stage(Scene& scene, int stage) override;
  Vec2 servo_stiffness(const Scene& scene) override;
  Vec2 servo_rates(const Scene& scene, AxisServos& servos, double sigma0, const Stress2& s, ServoAxes axes) override;
  void reset_servo() override { servo_.reset(); }
  void start_servo_from(const Scene& scene, const Stress2& s, double sigma0) override;
  bool refine_observation(const Scene& scene, Observation& o) const override;
  void save(StateWriter& w) const override;
  void load(StateReader& r) override;

  const CircularSpecimen& specimen() const { return specimen_; }

 private:
  void constrain_to_circle(Scene& scene, const Mat2& L);  // compaction, before the layer exists
  bool kinetic_;
  double servo_time_;
  CircularSpecimen specimen_;
  CircularServo servo_;
  std::vector<double> bounding_radius_;  // per grain, m (derived at setup)
};

}  // namespace clump2d
