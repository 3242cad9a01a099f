// gravity: a uniform body force m g on every grain with free translation.
// YADE: GravityEngine / NewtonIntegrator(gravity=...); LIGGGHTS: fix gravity.
#pragma once

#include "core/engine.hpp"

namespace clump2d {

class Gravity final : public Engine {
 public:
  explicit Gravity(ParamValues p) : Engine(std::move(p)), g_(params_.vector2("acceleration")) {}
  static std::vector<ParamSpec> param_specs() {
    return {vector2("acceleration", "m/s^2", std::nullopt, "gravitational acceleration, e.g. [0, -9.81]")};
  }
  const char* type() const override { return "gravity"; }
  void setup(Scene& scene) override;
  void step(Scene& scene) override;

 private:
  Vec2 g_;
};

}  // namespace clump2d
