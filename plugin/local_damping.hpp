// local_damping: Cundall's local non-viscous damping. Each force component (and the torque) is
// reduced by lambda times its magnitude, against the direction of motion of that component:
//   F_i <- F_i - lambda |F_i| sign(v_i)          (velocity = "half_step": PFC's form, v at t - dt/2)
//   F_i <- F_i (1 - lambda sign(F_i (v_i + a_i dt/2)))  (velocity = "predicted": YADE's form)
// Velocities are fluctuation velocities in a periodic cell, as in YADE.
// YADE: NewtonIntegrator(damping=lambda); LIGGGHTS: none (no local damping exists there).
#pragma once

#include "core/engine.hpp"

namespace clump2d {

class LocalDamping final : public Engine {
 public:
  explicit LocalDamping(ParamValues p);
  static std::vector<ParamSpec> param_specs();
  const char* type() const override { return "local_damping"; }
  void step(Scene& scene) override;

 private:
  double lambda_;
  bool predicted_;
};

}  // namespace clump2d
