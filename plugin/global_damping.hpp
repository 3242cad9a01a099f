// global_damping: mass-proportional viscous damping of every grain's (fluctuation) velocity and
// spin, F -= alpha m v, T -= alpha I omega, as in BALL/DISC (Cundall & Strack 1979) and the seed
// paper's "damping coefficient". alpha in 1/s.
// YADE: no direct equivalent (closest: NewtonIntegrator damping, which is non-viscous);
// LIGGGHTS: fix viscous (translational drag only).
#pragma once

#include "core/engine.hpp"

namespace clump2d {

class GlobalDamping final : public Engine {
 public:
  explicit GlobalDamping(ParamValues p) : Engine(std::move(p)), alpha_(params_.number("alpha")) {}
  static std::vector<ParamSpec> param_specs() {
    return {positive("alpha", "1/s", std::nullopt, "mass-proportional damping coefficient")};
  }
  const char* type() const override { return "global_damping"; }
  void step(Scene& scene) override;

 private:
  double alpha_;
};

}  // namespace clump2d
