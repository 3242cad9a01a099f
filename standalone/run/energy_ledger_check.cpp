#include "run/energy_ledger_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace clump2d {

namespace {
constexpr const char* kTermNames[] = {"friction_dissipation", "viscous_dissipation", "local_damping_dissipation",
                                      "dashpot_dissipation"};
}  // namespace

EnergyLedgerCheck::EnergyLedgerCheck(const Scene& s) {
  double r_min = std::numeric_limits<double>::infinity();
  for (double r : s.elements.radius) r_min = std::min(r_min, r);
  if (std::isfinite(r_min)) floor_ = 0.5 * s.stiffness.kn * (1e-3 * r_min) * (1e-3 * r_min);
}

void EnergyLedgerCheck::observe(const Scene& s) {
  const EnergyLedger& e = s.energy;
  // Net, as the balance is: a wall that takes energy back out takes it from what was put in.
  const double in = e.initial + e.boundary_work + e.gravity_work;
  const double terms[kTerms] = {e.friction_dissipation, e.viscous_dissipation, e.local_damping_dissipation,
                                e.dashpot_dissipation};
  const double allowed = (1.0 + kDissipationOverInputTolerance) * std::max(in, 0.0) + floor_;
  for (int k = 0; k < kTerms; ++k) {
    if (!(terms[k] > allowed)) continue;
    const double ratio = in > 0.0 ? terms[k] / in : std::numeric_limits<double>::infinity();
    if (first_step_[k] < 0) first_step_[k] = s.step;
    if (ratio > worst_[k]) {
      worst_[k] = ratio;
      worst_term_[k] = terms[k];
      worst_in_[k] = in;
    }
  }
}

double EnergyLedgerCheck::worst_ratio() const { return *std::max_element(worst_, worst_ + kTerms); }

std::vector<std::string> EnergyLedgerCheck::invalid_reasons() const {
  std::vector<std::string> out;
  for (int k = 0; k < kTerms; ++k) {
    if (first_step_[k] < 0) continue;
    char b[520];
    std::snprintf(b, sizeof b,
                  "energy ledger: %s reached %.4g J/m, %.3g x the energy put in (initial + boundary work + gravity work "
                  "= %.4g J/m; from step %lld), above the tolerance of %.2f x: energy was dissipated that the grains "
                  "never received, so the motion is not the physics' (a timestep above a stability limit, e.g. a stiff "
                  "moment spring: list critical_timestep, or lower dt)",
                  kTermNames[k], worst_term_[k], worst_[k], worst_in_[k], first_step_[k],
                  1.0 + kDissipationOverInputTolerance);
    out.push_back(b);
  }
  return out;
}

}  // namespace clump2d
