// The runner's numerical guards, checked after every step at O(1) cost (the scalars the engines
// set each step): non-finite energies or velocities, energy the grains never received, an overlap
// beyond the smaller element's radius (a physical crush between grains with prescribed motion, or
// contacts too soft / a timestep too large), and tunnelling (an element stepping more than half
// the smallest radius in one step). Each failure is one sentence that says which and what to do.
#pragma once

#include <string>

#include "core/scene.hpp"

namespace clump2d {

// (initial + work in - stored - dissipated) / scale: the energy ledger's relative error.
double energy_error(const Scene& s, double kinetic);

class StepGuard {
 public:
  explicit StepGuard(const Scene& s);  // the smallest element radius and the energy floor, once
  // "" when the state after this step is sound; otherwise why not.
  std::string check(const Scene& s) const;

 private:
  double r_min_ = 0.0;         // m
  double energy_floor_ = 0.0;  // J/m, one contact at 0.1 % overlap of the smallest element
};

}  // namespace clump2d
