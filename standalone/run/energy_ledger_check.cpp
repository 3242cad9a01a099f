#include "run/energy_ledger_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace clump2d {

namespace {

constexpr int kTerms = 4;
constexpr const char* kTermNames[kTerms] = {"friction_dissipation", "viscous_dissipation", "local_damping_dissipation",
                                            "dashpot_dissipation"};

struct Ledger {
  double in = 0.0;  // J/m, net, as the balance is: a wall that takes energy back out takes it from what was put in
  double terms[kTerms] = {0.0, 0.0, 0.0, 0.0};  // J/m
};

Ledger ledger_of(const Scene& s) {
  const EnergyLedger& e = s.energy;
  // user_work: velocity and position edits made from Python between steps (the module books them).
  return {e.initial + e.boundary_work + e.gravity_work + e.user_work,
          {e.friction_dissipation, e.viscous_dissipation, e.local_damping_dissipation, e.dashpot_dissipation}};
}

}  // namespace

double dissipation_over_input(const Scene& s) {
  const Ledger l = ledger_of(s);
  const double most = *std::max_element(l.terms, l.terms + kTerms);
  if (!(most > 0.0)) return 0.0;
  return l.in > 0.0 ? most / l.in : std::numeric_limits<double>::infinity();
}

std::vector<std::string> energy_ledger_reasons(const Scene& s) {
  double r_min = std::numeric_limits<double>::infinity();
  for (double r : s.elements.radius) r_min = std::min(r_min, r);
  const double floor = std::isfinite(r_min) ? 0.5 * s.stiffness.kn * (1e-3 * r_min) * (1e-3 * r_min) : 0.0;  // J/m
  const Ledger l = ledger_of(s);
  const double allowed = (1.0 + kDissipationOverInputTolerance) * std::max(l.in, 0.0) + floor;
  std::vector<std::string> out;
  for (int k = 0; k < kTerms; ++k) {
    if (!(l.terms[k] > allowed)) continue;
    char b[520];
    std::snprintf(b, sizeof b,
                  "energy ledger: %s reached %.4g J/m, %.3g x the energy put in (initial + boundary work + gravity work "
                  "+ user work = %.4g J/m), above the tolerance of %.2f x: energy was dissipated that the grains never received, so "
                  "the motion is not the physics' (a timestep above a stability limit, e.g. a stiff moment spring: list "
                  "critical_timestep, or lower dt)",
                  kTermNames[k], l.terms[k], l.in > 0.0 ? l.terms[k] / l.in : std::numeric_limits<double>::infinity(),
                  l.in, 1.0 + kDissipationOverInputTolerance);
    out.push_back(b);
  }
  return out;
}

}  // namespace clump2d
