#include "plugin/critical_timestep.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/contact_kinematics.hpp"
#include "core/input_error.hpp"
#include "core/scene.hpp"
#include "core/state_io.hpp"

namespace clump2d {

CriticalTimestep::CriticalTimestep(ParamValues p)
    : Engine(std::move(p)),
      safety_(params_.number("safety")),
      assume_(params_.number("contacts_per_element")),
      interval_(params_.integer("interval")) {}

std::vector<ParamSpec> CriticalTimestep::param_specs() {
  return {number("safety", "-", 0.5, 0.0, 10.0, "dt = safety * dt_crit (values > 1 are for stability tests)", true),
          integer("interval", 0, 0, 1e12, "recompute every this many steps from the actual contacts (0 = only at start)"),
          number("contacts_per_element", "-", 2.0, 0.0, 100.0,
                 "contacts assumed per element for grains with none yet (worst direction)")};
}

namespace {

// 1/sqrt(mass or inertia) of grain gi's DOF q (x, y, theta); 0 for a blocked DOF or no grain (a wall).
double dof_scale(const GrainArrays& g, int gi, int q) {
  if (gi < 0 || (g.blocked[gi] & (1u << q))) return 0.0;
  return std::sqrt(q < 2 ? g.inv_mass[gi] : g.inv_inertia[gi]);
}

// The rows of grains without contacts (count 0), from assumed ones.
void add_assumed_contacts(const Scene& scene, const std::vector<int>& count, double assume_contacts, std::vector<double>& row) {
  const auto& g = scene.grains;
  const auto& el = scene.elements;
  const double kn = scene.stiffness.kn, ks = scene.stiffness.ks, kr_factor = scene.stiffness.kr_factor;
  // Grains without contacts: each element gets `assume_contacts` normal and tangential contacts
  // with an identical grain, with every |J| entry at its bound (|d_x|, |d_y| <= 1,
  // |arm x d| <= |offset| + r) at once: a bound, not a configuration.
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (count[i] > 0) continue;
    const int gi = static_cast<int>(i);
    const int e0 = g.first_element[i], e1 = e0 + g.element_count[i];
    for (int e = e0; e < e1; ++e) {
      const double arm = std::hypot(el.ox[e], el.oy[e]) + el.radius[e];
      const double ja[3] = {dof_scale(g, gi, 0), dof_scale(g, gi, 1), arm * dof_scale(g, gi, 2)};
      const double l1 = 2.0 * (ja[0] + ja[1] + ja[2]);
      for (int q = 0; q < 3; ++q) row[3 * i + q] += assume_contacts * (kn + ks) * ja[q] * l1;
      // The moment spring with an identical element (R = r / 2) of an identical grain.
      if (kr_factor > 0.0) {
        const double kr = kr_factor * ks * 0.25 * el.radius[e] * el.radius[e];
        const double s2 = dof_scale(g, gi, 2);
        row[3 * i + 2] += assume_contacts * kr * s2 * (2.0 * s2);
      }
    }
  }
}

}  // namespace

double critical_timestep(const Scene& scene, double assume_contacts) {
  const double kn = scene.stiffness.kn, ks = scene.stiffness.ks;
  if (!(kn > 0.0)) throw std::runtime_error("critical_timestep needs a contact law listed before it");
  const auto& g = scene.grains;
  const std::size_t n = g.size();
  // Gershgorin on the symmetric, mass-normalised matrix M^-1/2 K M^-1/2, whose eigenvalues are the
  // squared angular frequencies. Scaling each DOF by 1/sqrt(its mass or inertia) makes the bound
  // unit-consistent (translation and rotation rows compare in 1/s^2). Blocked DOFs have infinite
  // mass and drop out. Row sums per grain DOF (x, y, theta), 1/s^2.
  std::vector<double> row(3 * n, 0.0);
  std::vector<int> count(n, 0);
  auto scale = [&](int gi, int q) { return dof_scale(g, gi, q); };
  auto add = [&](int ga, int gb, Vec2 arm_a, Vec2 arm_b, Vec2 d, double k) {
    const double ja[3] = {std::fabs(d.x) * scale(ga, 0), std::fabs(d.y) * scale(ga, 1),
                          std::fabs(cross(arm_a, d)) * scale(ga, 2)};
    const double jb[3] = {std::fabs(d.x) * scale(gb, 0), std::fabs(d.y) * scale(gb, 1),
                          gb >= 0 ? std::fabs(cross(arm_b, d)) * scale(gb, 2) : 0.0};
    const double l1 = ja[0] + ja[1] + ja[2] + jb[0] + jb[1] + jb[2];
    for (int q = 0; q < 3; ++q) {
      row[3 * ga + q] += k * ja[q] * l1;
      if (gb >= 0) row[3 * gb + q] += k * jb[q] * l1;
    }
  };
  // rolling_resistance's moment spring kr acts on the relative spin only: J = [-1 on theta_a, +1 on
  // theta_b], scaled by 1/sqrt(I) of each clump, so the rotation rows get kr |J_q| (|J_a| + |J_b|)
  // (omega^2 = 2 kr / I for two equal grains). Listed only with a moment spring (kr_factor > 0).
  const double kr_factor = scene.stiffness.kr_factor;
  auto add_moment_spring = [&](int ga, int gb, double kr) {
    const double ja = scale(ga, 2), jb = scale(gb, 2);
    row[3 * ga + 2] += kr * ja * (ja + jb);
    if (gb >= 0) row[3 * gb + 2] += kr * jb * (ja + jb);
  };
  const auto& el = scene.elements;
  for (const ElementPair& p : scene.pairs) {
    if (!p.touching) continue;
    Vec2 image;
    const Vec2 sep = pair_separation(scene, p, image);
    const PairFrame f = pair_frame(scene, p, sep, image, norm(sep));
    add(f.grain_a, f.grain_b, f.arm_a, f.arm_b, f.n, kn);
    add(f.grain_a, f.grain_b, f.arm_a, f.arm_b, f.t, ks);
    if (kr_factor > 0.0) {
      const double reff = el.radius[p.a] * el.radius[p.b] / (el.radius[p.a] + el.radius[p.b]);
      add_moment_spring(f.grain_a, f.grain_b, kr_factor * ks * reff * reff);
    }
    ++count[f.grain_a];
    ++count[f.grain_b];
  }
  for (const WallPair& p : scene.wall_pairs) {
    if (!p.touching) continue;
    const WallFrame f = wall_frame(scene, p, wall_gap(scene, p));
    add(f.grain, -1, f.arm, {}, f.n, kn);
    add(f.grain, -1, f.arm, {}, f.t, ks);
    if (kr_factor > 0.0) {
      const double r = el.radius[p.element];
      add_moment_spring(f.grain, -1, kr_factor * ks * r * r);
    }
    ++count[f.grain];
  }
  if (assume_contacts > 0.0) add_assumed_contacts(scene, count, assume_contacts, row);
  double omega2 = 0.0;
  for (double r : row) omega2 = std::max(omega2, r);
  if (omega2 <= 0.0) return std::numeric_limits<double>::infinity();
  return 2.0 / std::sqrt(omega2);
}

void CriticalTimestep::setup(Scene& scene) {
  // The estimate is a lower bound of the stability limit (Gershgorin): a safety up to 1 is stable
  // by construction, above it only a stability test means it.
  if (safety_ > 1.0 && !scene.allow_unstable_dt)
    throw InputError(scene.scene_file, "engine.critical_timestep.safety",
                     "safety " + std::to_string(safety_) + " > 1 runs above the critical timestep; set "
                     "scene.allow_unstable_dt = true if that is the point (a stability test)");
  const bool keep = restored_ && dt_set_ > 0.0 && kn_set_ == scene.stiffness.kn && ks_set_ == scene.stiffness.ks;
  restored_ = false;
  if (keep) {
    scene.dt = dt_set_;
    return;
  }
  const double crit = critical_timestep(scene, assume_);
  if (!std::isfinite(crit)) throw std::runtime_error("critical_timestep: no grain can move, dt undefined");
  scene.dt = dt_set_ = safety_ * crit;
  kn_set_ = scene.stiffness.kn;
  ks_set_ = scene.stiffness.ks;
}

void CriticalTimestep::step(Scene& scene) {
  if (interval_ <= 0 || scene.step == 0 || scene.step % interval_ != 0) return;
  const double crit = critical_timestep(scene, assume_);
  if (std::isfinite(crit)) {
    scene.dt = dt_set_ = safety_ * crit;
    kn_set_ = scene.stiffness.kn;
    ks_set_ = scene.stiffness.ks;
  }
}

void CriticalTimestep::save_state(StateWriter& w) const {
  w.f64(dt_set_);
  w.f64(kn_set_);
  w.f64(ks_set_);
}

void CriticalTimestep::load_state(StateReader& r) {
  // Not checked for finiteness: a NaN fails setup's comparisons, and the timestep is recomputed.
  dt_set_ = r.f64();
  kn_set_ = r.f64();
  ks_set_ = r.f64();
  restored_ = true;
}

}  // namespace clump2d
