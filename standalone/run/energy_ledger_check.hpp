// The energy ledger's dissipation terms against the energy put in, checked after every step at O(1)
// cost. Energy is conserved: initial + boundary work + gravity work = kinetic + elastic + the sum of
// the dissipations, so no single dissipation (friction with the rolling slip, viscous, local
// damping, dashpot) can exceed the energy put in, all of which it would have had to take. A term
// that does is booked from motion the integration invented (a timestep above a stability limit,
// e.g. a stiff moment spring on a fixed dt), and the run that carries it is not a result: exit 4.
#pragma once

#include <string>
#include <vector>

#include "core/scene.hpp"

namespace clump2d {

// A term may exceed the energy put in by this fraction before the run is invalid: the ledger closes
// to the integrator's accuracy (|energy_error| of the valid test scenes below 1e-2), so 10 % above
// is no round-off and no trapezoid lag. A stated round number (docs/exit-codes.md).
constexpr double kDissipationOverInputTolerance = 0.10;

class EnergyLedgerCheck {
 public:
  explicit EnergyLedgerCheck(const Scene& s);  // the energy floor, once
  void observe(const Scene& s);                // after a step
  // One sentence per term that exceeded the energy put in (the first step it did, its worst ratio).
  std::vector<std::string> invalid_reasons() const;
  double worst_ratio() const;  // largest term / energy put in seen, - (0 before any dissipation)

 private:
  static constexpr int kTerms = 4;
  double floor_ = 0.0;  // J/m: one contact at 0.1 % overlap of the smallest element (StepGuard's floor)
  double worst_[kTerms] = {0.0, 0.0, 0.0, 0.0};
  double worst_term_[kTerms] = {0.0, 0.0, 0.0, 0.0}, worst_in_[kTerms] = {0.0, 0.0, 0.0, 0.0};  // J/m
  long long first_step_[kTerms] = {-1, -1, -1, -1};
};

}  // namespace clump2d
