// contact_dashpot: viscous dashpots in parallel with the contact springs, normal and tangential,
// each a fraction zeta of the critical damping of the two-grain contact oscillator:
//   c_n = 2 zeta_n sqrt(m_eff kn),  c_t = 2 zeta_t sqrt(m_eff ks),  m_eff = m_a m_b / (m_a + m_b)
// (m_eff = the grain's mass against a wall). For a linear spring and an unclipped dashpot the
// coefficient of restitution is exp(-pi zeta / sqrt(1 - zeta^2)). With no_tension (default) the
// dashpot may not make the total normal force attractive (then restitution is a little higher).
// The dashpot force does not enter the Coulomb limit of the spring (PFC's convention).
// YADE: ViscElPhys' cn/cs (Law2_ScGeom_ViscElPhys_Basic); LIGGGHTS: the damping term of hooke.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/contact_kinematics.hpp"
#include "core/engine.hpp"
#include "plugin/pair_loop.hpp"

namespace clump2d {

// The per-step constants of the element-pair dashpots: critical damping 2 sqrt(m k) =
// 2 sqrt(k) sqrt(m), with 2 zeta sqrt(kn), 2 zeta sqrt(ks) once per step (N s/m^2 per sqrt(kg/m)).
struct DashpotCoefficients {
  double cn_unit = 0.0, ct_unit = 0.0;
  bool no_tension = true;
};

// A grain whose translation is blocked cannot take part in the contact oscillator: it counts as
// infinite mass (as a wall), so the damping ratio is that of the free grain's oscillator.
CLUMP2D_HOT_INLINE double dashpot_inv_mass(const GrainArrays& g, int i) { return (g.blocked[i] & kBlockedTranslation) == kBlockedTranslation ? 0.0 : g.inv_mass[i]; }

// The dashpot of one touching element pair on its frame f, the spring's normal force this step
// being normal_force (N/m): the force on b (N/m), the energy it dissipates this step (J/m) and the
// servo's viscous terms (Scene::axis_viscosity_sum). False (nothing) if both grains are fixed.
// One function for the dashpot's own pass and for the pass of a law it is fused into.
CLUMP2D_HOT_INLINE bool dashpot_pair(const Scene& s, const DashpotCoefficients& d, const PairFrame& f, double normal_force,
                         Vec2& force, double& damped, Vec2& viscosity) {
  const double inv_sum = dashpot_inv_mass(s.grains, f.grain_a) + dashpot_inv_mass(s.grains, f.grain_b);
  if (inv_sum <= 0.0) return false;
  const double sqrt_m = std::sqrt(1.0 / inv_sum);  // sqrt of the effective mass, sqrt(kg/m)
  const double cn = d.cn_unit * sqrt_m, ct = d.ct_unit * sqrt_m;
  const double vn = dot(f.v_rel, f.n), vt = dot(f.v_rel, f.t);
  double dn = -cn * vn;
  if (d.no_tension) dn = std::max(dn, -normal_force);
  const double dtf = -ct * vt;
  damped = -((dn * vn + dtf * vt) * s.dt);
  // The viscous stress answers the cell's strain rate within the same step: the stress servo
  // needs it beside the elastic stiffness.
  viscosity = pair_axis_stiffness(f, cn, ct);
  force = dn * f.n + dtf * f.t;
  return true;
}

class ContactDashpot final : public Engine {
 public:
  explicit ContactDashpot(ParamValues p);
  static std::vector<ParamSpec> param_specs();
  const char* type() const override { return "contact_dashpot"; }
  void step(Scene& scene) override;

  // Fusion into a spring law's pass (linear_spring listed directly before this engine, nothing in
  // between that could move the grains): the law evaluates dashpot_pair on the frame it has just
  // computed, in its own pass, and books the dashpots' energy and viscous terms; this engine's step
  // then only does the element-wall dashpots. The same forces to round-off (the spring and dashpot
  // forces of a pair are added before they reach the grains) for one pass over the contacts
  // instead of two: the second pass gathered the same positions and velocities again (20-24 % of
  // the 1000-grain step). `fuse = false` keeps the separate pass.
  bool fusable() const { return fuse_; }
  void set_fused(bool fused) { fused_ = fused; }
  bool fused() const { return fused_; }
  DashpotCoefficients coefficients(const Scene& scene) const;

 private:
  double zeta_n_, zeta_t_;
  bool no_tension_, fuse_;
  bool fused_ = false;  // set by the law's setup (run before this engine's, in the listed order)
  PairPassScratch scratch_;  // the pair pass's per-thread active lists and contributions (pair_loop.hpp)

  // The element-pair dashpots in their own pass (not fused); AxisSums: book the servo's viscous
  // terms (Scene::axis_sums_requested). Returns the energy they dissipate this step (J/m).
  template <bool AxisSums>
  double pair_pass(Scene& scene);
};

}  // namespace clump2d
