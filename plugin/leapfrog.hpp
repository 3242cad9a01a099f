// leapfrog: central-difference (velocity Verlet in kick-drift form) Newton-Euler integration of
// each grain's x, y and theta; element world positions are derived from the grain afterwards.
// In a periodic cell, grains carry fluctuation velocities and move with the affine field too:
// x += (v + L x) dt, and the cell deforms as H += L H dt (YADE's NewtonIntegrator with a
// periodic cell, homotheticity off). Walls move with their velocity.
// YADE: NewtonIntegrator (damping=0); LIGGGHTS: fix nve/sphere (fix rigid for clumps).
#pragma once

#include <vector>

#include "core/engine.hpp"

namespace clump2d {

class Leapfrog final : public Engine {
 public:
  explicit Leapfrog(ParamValues p) : Engine(std::move(p)) {}
  static std::vector<ParamSpec> param_specs() { return {}; }
  const char* type() const override { return "leapfrog"; }
  void step(Scene& scene) override;
};

}  // namespace clump2d
