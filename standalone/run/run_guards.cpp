#include "run/run_guards.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/math2.hpp"

namespace clump2d {

namespace {
// 3.4e-07, not std::to_string's 0.000000.
std::string g4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// The element pair with the deepest overlap relative to its smaller radius, and whether both of
// its grains move as prescribed (translation blocked in x and y, or the driven boundary layer):
// only then is an overlap beyond a radius the prescribed motion's doing, not the timestep's.
std::string overlap_reason(const Scene& s) {
  const auto& el = s.elements;
  double worst = -1.0;
  int ga = -1, gb = -1;
  for (const ElementPair& p : s.pairs) {
    if (!p.touching) continue;
    const Vec2 img = s.image_offset(p.image_x, p.image_y);
    const double dx = el.wx[p.b] + img.x - el.wx[p.a], dy = el.wy[p.b] + img.y - el.wy[p.a];
    const double overlap = el.radius[p.a] + el.radius[p.b] - std::sqrt(dx * dx + dy * dy);
    const double ratio = overlap / std::min(el.radius[p.a], el.radius[p.b]);
    if (ratio > worst) {
      worst = ratio;
      ga = el.grain[p.a];
      gb = el.grain[p.b];
    }
  }
  const double ratio = std::max(worst, s.max_overlap_ratio);
  if (ga >= 0) {
    auto prescribed = [&](int g) {
      const std::uint8_t b = s.grains.blocked[static_cast<std::size_t>(g)];
      return (b & kBlockedTranslation) == kBlockedTranslation || no_mutual_contacts(b);
    };
    if (prescribed(ga) && prescribed(gb))
      return "physical crush: grains " + std::to_string(ga) + " and " + std::to_string(gb) +
             ", both moving as prescribed (blocked DOFs or the driven layer), overlap by " + g4(ratio) +
             " x the smaller element radius; the prescribed motion drives them into each other and no timestep "
             "fixes it (change the boundary motion or free one of them)";
    std::string why = "an overlap of " + g4(ratio) + " x the smaller element radius between grains " + std::to_string(ga) +
                      " and " + std::to_string(gb) + " (max_overlap_ratio > 1): the contacts are too soft for the load or "
                      "the timestep too large (dt = " + g4(s.dt) + " s); raise kn or lower dt";
    // One of the two moves as prescribed (a circular specimen's driven layer, a blocked grain): the
    // load may be the prescribed motion's, unbounded (1000-grain circle, high seed 6: a free grain
    // crushed against the layer, its overlap growing with the axial strain from 2 to 14 %).
    if (prescribed(ga) != prescribed(gb))
      why += "; or, since grain " + std::to_string(prescribed(ga) ? ga : gb) +
             " moves as prescribed (blocked DOFs or the driven layer), the prescribed motion presses a grain that cannot "
             "get away (a jam at the boundary), which no timestep fixes";
    return why;
  }
  return "an overlap of " + g4(ratio) + " x the smaller element radius (max_overlap_ratio > 1): the contacts are too soft "
         "for the load or the timestep too large (dt = " + g4(s.dt) + " s)";
}
}  // namespace

double energy_error(const Scene& s, double kinetic) {
  const EnergyLedger& e = s.energy;
  const double in = e.initial + e.boundary_work + e.gravity_work + e.user_work;
  // After a step, the integrator's time-centred kinetic energy (at the time of elastic_energy).
  if (s.step > 0) kinetic = s.kinetic_centred;
  const double out = s.elastic_energy + kinetic + e.friction_dissipation + e.viscous_dissipation +
                     e.local_damping_dissipation + e.dashpot_dissipation;
  const double scale = std::max({std::fabs(in), std::fabs(out), 1e-300});
  return (in - out) / scale;
}

StepGuard::StepGuard(const Scene& s) {
  r_min_ = std::numeric_limits<double>::infinity();
  for (double r : s.elements.radius) r_min_ = std::min(r_min_, r);
  energy_floor_ = 0.5 * s.stiffness.kn * (1e-3 * r_min_) * (1e-3 * r_min_);
}

std::string StepGuard::check(const Scene& s) const {
  const double kinetic = s.kinetic_centred;
  if (!std::isfinite(kinetic) || !std::isfinite(s.elastic_energy) || !std::isfinite(s.max_step_displacement))
    return "non-finite energy or velocity: the timestep is too large for the stiffness and masses (dt = " + g4(s.dt) + " s)";
  if (s.max_overlap_ratio > 1.0) return overlap_reason(s);
  // Growth an unstable integration shows long before anything turns non-finite: the energy stored
  // in the grains (kinetic + elastic) can never exceed what was put in (initial + boundary work +
  // gravity work + the user's work through the Python views, as magnitudes so that a wall moving
  // out cannot hide growth); a factor 10 above it plus the floor (so that a scene at rest with
  // nothing put in is not flagged by round-off) is growth no dissipation-free error makes.
  const EnergyLedger& e = s.energy;
  const double in = std::fabs(e.initial) + std::fabs(e.boundary_work) + std::fabs(e.gravity_work) + std::fabs(e.user_work);
  const double stored = kinetic + s.elastic_energy;
  if (stored > 10.0 * in + energy_floor_)
    return "kinetic + elastic energy " + g4(stored) + " J/m exceeds 10 x the energy put in (initial + boundary work + "
           "gravity work" + (e.user_work != 0.0 ? " + user work" : "") + " = " + g4(in) + " J/m): the timestep is too large for the stiffness and masses (dt = " + g4(s.dt) + " s)";
  // An element that steps more than half the smallest radius in one step can step over a contact
  // (or deep into one) before any force acts: at that speed the timestep resolves nothing.
  if (s.max_step_displacement > 0.5 * r_min_)
    return "tunnelling: an element moved up to " + g4(s.max_step_displacement) + " m in one step (about " +
           g4(s.max_step_displacement / s.dt) + " m/s), more than half the smallest element radius (" + g4(r_min_) +
           " m): contacts can be stepped over; lower dt (critical_timestep safety, or a fixed dt) or the velocities";
  return "";
}

}  // namespace clump2d
