#include "plugin/contact_dashpot.hpp"

#include <algorithm>
#include <cmath>

#include "core/contact_kinematics.hpp"
#include "core/scene.hpp"
#include "plugin/pair_loop.hpp"

namespace clump2d {

ContactDashpot::ContactDashpot(ParamValues p)
    : Engine(std::move(p)),
      zeta_n_(params_.number("zeta_n")),
      zeta_t_(params_.number("zeta_t")),
      no_tension_(params_.boolean("no_tension")),
      fuse_(params_.boolean("fuse")) {}

std::vector<ParamSpec> ContactDashpot::param_specs() {
  return {number("zeta_n", "-", 0.0, 0.0, 1.0, "normal damping ratio (fraction of critical)"),
          number("zeta_t", "-", 0.0, 0.0, 1.0, "tangential damping ratio (fraction of critical)"),
          boolean("no_tension", true, "limit the normal dashpot so the total normal force stays >= 0"),
          boolean("fuse", true,
                  "evaluate the element-pair dashpots in the pass of a linear_spring listed directly before "
                  "(same forces to round-off, one pass over the contacts instead of two)")};
}

DashpotCoefficients ContactDashpot::coefficients(const Scene& scene) const {
  return {2.0 * zeta_n_ * std::sqrt(scene.stiffness.kn), 2.0 * zeta_t_ * std::sqrt(scene.stiffness.ks), no_tension_};
}

template <bool AxisSums>
double ContactDashpot::pair_pass(Scene& scene) {
  PairTotals totals;
  const DashpotCoefficients d = coefficients(scene);
  // One touching pair; may run on several threads (pair_loop.hpp): reads only, the contribution
  // carries the force. The pass visits the touching pairs alone (Scene::touching_pairs): the ~90 %
  // of candidates apart cost nothing.
  run_touching_pass<AxisSums>(scene, scratch_, totals, [&](PairKey& k, ElementPair& p, double*, PairContribution& c, double&) CLUMP2D_PAIR_KERNEL {
    Vec2 image;
    const Vec2 sep = pair_separation(scene, k, image);
    const PairFrame f = pair_frame(scene, k, sep, image, norm(sep));
    Vec2 force;
    if (dashpot_pair(scene, d, f, p.normal_force, force, c.damped, c.viscosity)) set_pair_force(c, f, force);
  });
  if constexpr (AxisSums) scene.axis_viscosity_sum = scene.axis_viscosity_sum + totals.viscosity;
  return totals.damped;
}

void ContactDashpot::step(Scene& scene) {
  const double kn = scene.stiffness.kn, ks = scene.stiffness.ks;
  const auto& g = scene.grains;
  const double dt = scene.dt;
  double work = 0.0;
  const auto inv_mass = [&](int i) { return dashpot_inv_mass(g, i); };
  if (!fused_) work = scene.axis_sums_requested ? pair_pass<true>(scene) : pair_pass<false>(scene);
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
