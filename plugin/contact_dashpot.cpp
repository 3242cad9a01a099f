#include "plugin/contact_dashpot.hpp"

#include <algorithm>
#include <cmath>

#include "core/scene.hpp"
#include "plugin/contact_kinematics.hpp"
#include "plugin/pair_loop.hpp"

namespace clump2d {

ContactDashpot::ContactDashpot(ParamValues p)
    : Engine(std::move(p)),
      zeta_n_(params_.number("zeta_n")),
      zeta_t_(params_.number("zeta_t")),
      no_tension_(params_.boolean("no_tension")) {}

std::vector<ParamSpec> ContactDashpot::param_specs() {
  return {number("zeta_n", "-", 0.0, 0.0, 1.0, "normal damping ratio (fraction of critical)"),
          number("zeta_t", "-", 0.0, 0.0, 1.0, "tangential damping ratio (fraction of critical)"),
          boolean("no_tension", true, "limit the normal dashpot so the total normal force stays >= 0")};
}

void ContactDashpot::step(Scene& scene) {
  const double kn = scene.stiffness.kn, ks = scene.stiffness.ks;
  const auto& g = scene.grains;
  const double dt = scene.dt;
  double work = 0.0;
  // A grain whose translation is blocked cannot take part in the contact oscillator: it counts as
  // infinite mass (as a wall), so the damping ratio is that of the free grain's oscillator.
  const auto inv_mass = [&](int i) { return (g.blocked[i] & 3) == 3 ? 0.0 : g.inv_mass[i]; };
  PairTotals totals;
  const double zeta_n = zeta_n_, zeta_t = zeta_t_;
  const bool no_tension = no_tension_;
  // Critical damping 2 sqrt(m k) = 2 sqrt(k) sqrt(m): sqrt(kn), sqrt(ks) once per step, one square
  // root per pair (N s/m^2 per sqrt(kg/m)).
  const double cn_unit = 2.0 * zeta_n * std::sqrt(kn), ct_unit = 2.0 * zeta_t * std::sqrt(ks);
  // One touching pair; may run on several threads (pair_loop.hpp): reads only, the contribution
  // carries the force. The pass visits the touching pairs alone (Scene::touching_pairs): the ~90 %
  // of candidates apart cost nothing.
  run_touching_pass(scene, scratch_, totals, [&](PairKey& k, ElementPair& p, PairContribution& c, double&) CLUMP2D_PAIR_KERNEL {
    Vec2 image;
    const Vec2 sep = pair_separation(scene, k, image);
    const PairFrame f = pair_frame(scene, k, sep, image, norm(sep));
    const double inv_sum = inv_mass(f.grain_a) + inv_mass(f.grain_b);
    if (inv_sum <= 0.0) return;
    const double sqrt_m = std::sqrt(1.0 / inv_sum);  // sqrt of the effective mass, sqrt(kg/m)
    const double cn = cn_unit * sqrt_m, ct = ct_unit * sqrt_m;
    const double vn = dot(f.v_rel, f.n), vt = dot(f.v_rel, f.t);
    double dn = -cn * vn;
    if (no_tension) dn = std::max(dn, -p.normal_force);
    const double dtf = -ct * vt;
    c.damped = -((dn * vn + dtf * vt) * dt);
    // The viscous stress answers the cell's strain rate within the same step: the stress servo
    // needs it beside the elastic stiffness (Scene::axis_viscosity_sum).
    c.viscosity = pair_axis_stiffness(f, cn, ct);
    set_pair_force(c, f, dn * f.n + dtf * f.t);
  });
  work = totals.damped;
  scene.axis_viscosity_sum = scene.axis_viscosity_sum + totals.viscosity;
  for (const WallPair& p : scene.wall_pairs) {
    if (!p.touching) continue;
    const WallFrame f = wall_frame(scene, p, wall_gap(scene, p));
    const double inv_m = inv_mass(f.grain);
    if (inv_m <= 0.0) continue;
    const double m_eff = 1.0 / inv_m;
    const double vn = dot(f.v_rel, f.n), vt = dot(f.v_rel, f.t);
    double dn = -2.0 * zeta_n_ * std::sqrt(m_eff * kn) * vn;
    if (no_tension_) dn = std::max(dn, -p.normal_force);
    const double dtf = -2.0 * zeta_t_ * std::sqrt(m_eff * ks) * vt;
    work -= (dn * vn + dtf * vt) * dt;
    apply_wall_force(scene, f, p.wall, dn * f.n + dtf * f.t);
  }
  scene.energy.dashpot_dissipation += work;
}

}  // namespace clump2d
