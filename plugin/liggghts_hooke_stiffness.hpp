// liggghts_hooke_stiffness: term-by-term twin of LIGGGHTS 3.8's
//   pair_style gran model hooke/stiffness tangential history limitForce on tangential_damping off
// (src/normal_model_hooke_stiffness.h, tangential_model_history.h, surface_model_default.h,
// pair_gran_base.h), for the cross-check in validation/liggghts. YADE: none (see linear_spring).
//
// Per element pair (LIGGGHTS' atom i = element b, j = element a, so en = n from a to b; forces per
// unit thickness, N/m; the 2-D slab of thickness 1 m gives LIGGGHTS' dimension-2 numbers as is):
//   velocity    v_rel = velocity of b's material point at the contact point minus a's (grain
//               velocity + spin x arm, as surface_model_default: v_i - v_j - (c_i w_i + c_j w_j) x en,
//               c = r - delta/2); vn = v_rel . n, vt = v_rel - vn n. In a periodic cell LIGGGHTS'
//               fix deform (remap x) moves the atoms affinely but their velocities carry no affine
//               part, so its contact velocities do not see L x: affine_velocity = false (default)
//               does the same, true adds L * branch as linear_spring does.
//   normal      Fn = kn delta - gamma_n m_eff vn, m_eff = m_a m_b / (m_a + m_b) with the *grain*
//               (body) masses, as pair_gran's mass_rigid for fix rigid (the grain's mass against a
//               wall); limit_force: Fn < 0 -> 0.
//   tangential  the spring stores a displacement s (m, a 2-vector in ElementPair::shear_x/shear_y,
//               world frame), in LIGGGHTS' order: s += vt dt; then s -= (s . n) n (projection onto
//               the current tangent, not norm-preserving); Ft = -kt s (force on b); if kt |s| > mu |Fn|
//               then Ft *= mu |Fn| / (kt |s|) and s = -Ft / kt. No tangential damping.
//   force       Fn n + Ft on b at the contact point (r - delta/2 from each centre), the opposite on
//               a; history is zeroed as soon as the elements separate (surfacesClose).
// Walls: the same law with n = the wall normal, m_eff = the grain mass and wall_mu, which a stage's
// friction override leaves (plugin/coulomb_friction.hpp; the LIGGGHTS driver's grain-wall
// coefficientFriction).
// Energy: elastic (kn delta^2 + kt |s|^2)/2; slip dissipates mu|Fn| (kt |s_trial| - mu|Fn|) / kt;
// the normal dashpot's work (including the limitForce clip) is counted as dashpot dissipation.
#pragma once

#include <cmath>
#include <type_traits>
#include <vector>

#include "core/params.hpp"
#include "plugin/contact_law.hpp"
#include "plugin/coulomb_friction.hpp"

namespace clump2d {

// What LIGGGHTS' granular pair styles share, whatever their normal model: a contact while rsq <
// radsum^2 (pair_gran_base), and surfacesClose zeroes the history as soon as the elements separate,
// its spring energy not booked (the twins book what LIGGGHTS would: nothing); one pass variant.
// The LIGGGHTS twins (liggghts_hooke_stiffness, liggghts_hertz) take them.
struct LiggghtsContactRules {
  static constexpr bool kTouchAtContact = false;  // pair_gran_base: rsq < radsum^2
  template <class F>
  void dispatch(F&& f) const {
    f(std::false_type{});
  }
  template <class V>
  CLUMP2D_HOT_INLINE static bool in_contact(V, double d2, double reach2, bool) {
    return d2 < reach2;
  }
  template <class V>
  CLUMP2D_HOT_INLINE static bool wall_in_contact(V, double distance, double radius, bool) {
    return distance < radius;
  }
  template <class V>
  CLUMP2D_HOT_INLINE double end(V, double* h) const {
    h[0] = h[1] = 0.0;
    return 0.0;
  }
};

struct LiggghtsHookeStiffnessKernel : LiggghtsContactRules {
  static constexpr const char* kType = "liggghts_hooke_stiffness";
  static constexpr bool kFusesDashpot = false;    // its damping is its own normal term (gamma_n)
  static std::vector<ParamSpec> param_specs();
  // The tangential spring displacement (m), a vector: it flips with a pair.
  static std::vector<HistorySlot> history_slots() {
    return {{"shear_x", HistoryFlip::negate, "m"}, {"shear_y", HistoryFlip::negate, "m"}};
  }
  explicit LiggghtsHookeStiffnessKernel(const ParamValues& p);
  double kn() const { return kn_; }
  double ks() const { return kt_; }

  struct Step {
    double dt;                 // s
    FrictionInForce friction;  // this step's (a protocol stage may override the element pairs' mu)
    bool remove_affine;        // periodic cell, affine_velocity = false: LIGGGHTS' remap x velocities
  };
  Step prepare(const Scene& scene, double friction_override) const;
  // |Fs| at which an element pair (a wall contact) with normal force fn (N/m) slides
  // (ContactLaw::slip_limit).
  double slip_limit(const Step& step, double fn, bool wall) const {
    return step.friction.limit(std::fabs(fn), wall);
  }
  template <class V>
  CLUMP2D_HOT_INLINE ContactForce pair(V, const Step& step, const Scene& scene, const PairFrame& f, const PairKey&, double* h) const {
    Vec2 v_rel = f.v_rel;
    if (step.remove_affine) v_rel = v_rel - scene.cell.velocity_gradient * f.branch;
    const double ma = scene.grains.mass[f.grain_a], mb = scene.grains.mass[f.grain_b];
    return contact(f.n, f.overlap, v_rel, ma * mb / (ma + mb), step, false, h);
  }
  template <class V>
  CLUMP2D_HOT_INLINE ContactForce wall(V, const Step& step, const Scene& scene, const WallFrame& f, const WallPair&, double* h) const {
    return contact(f.n, f.overlap, f.v_rel, scene.grains.mass[f.grain], step, true, h);
  }

 private:
  // One contact in LIGGGHTS' order (normal model, then tangential history model); h: the spring
  // displacement (m), updated in place. m_eff in kg/m.
  CLUMP2D_HOT_INLINE ContactForce contact(Vec2 n, double overlap, Vec2 v_rel, double m_eff, const Step& step, bool wall,
                                          double* h) const;

  double kn_, kt_, gamma_n_;
  CoulombFriction friction_;
  bool limit_force_, affine_velocity_;
};

using LiggghtsHookeStiffness = ContactLaw<LiggghtsHookeStiffnessKernel>;

namespace detail {
// One LIGGGHTS contact in its order: the normal model's force Fn = kn overlap - gamma vn (limitForce:
// never attractive), then the tangential history model (s += vt dt, projected onto the tangent
// plane; Ft = -kt s, truncated at mu |Fn|, mu the pair's or, `wall`, the wall's). kn, kt: this
// contact's stiffness (N/m per m), gamma its normal dashpot (N s/m per m), normal_elastic the normal
// spring's energy (J/m); h: the spring displacement (m), updated in place. Shared by the
// hooke/stiffness and hertz normal models.
CLUMP2D_HOT_INLINE ContactForce liggghts_contact(Vec2 n, double overlap, Vec2 v_rel, double kn, double kt, double gamma,
                                                 bool limit_force, const FrictionInForce& friction, bool wall, double dt,
                                                 double normal_elastic, double* h) {
  ContactForce r;
  const double vn = dot(v_rel, n);
  const Vec2 vt = v_rel - vn * n;
  const double fn_contact = kn * overlap;
  double fn = fn_contact - gamma * vn;
  if (limit_force && fn < 0.0) fn = 0.0;

  Vec2 shear{h[0], h[1]};
  shear = shear + dt * vt;
  shear = shear - dot(shear, n) * n;
  const double shrmag = norm(shear);
  Vec2 ft = -kt * shear;
  const double ft_shear = kt * shrmag;
  const double ft_friction = friction.limit(std::fabs(fn), wall);
  if (ft_shear > ft_friction) {
    if (shrmag != 0.0) {
      ft = (ft_friction / ft_shear) * ft;
      // Work of the force carried over the slip this step, limit * (|Ft_trial| - limit) / kt (as
      // linear_spring): the trial-spring energy difference would also count the kt (vt dt)^2 / 2
      // that was never work.
      r.dissipated = ft_friction * (ft_shear - ft_friction) / kt;
      shear = (-1.0 / kt) * ft;
    } else {
      ft = {0.0, 0.0};
    }
  }
  h[0] = shear.x;
  h[1] = shear.y;
  r.force = fn * n + ft;
  r.normal_force = fn;
  r.shear_force = dot(ft, Vec2{-n.y, n.x});
  r.dashpot_fn = fn;
  r.elastic = normal_elastic + 0.5 * kt * dot(shear, shear);
  // The normal dashpot's work, the limitForce clip included.
  r.damped = -(fn - fn_contact) * vn * dt;
  return r;
}
}  // namespace detail

CLUMP2D_HOT_INLINE ContactForce LiggghtsHookeStiffnessKernel::contact(Vec2 n, double overlap, Vec2 v_rel, double m_eff,
                                                                       const Step& step, bool wall, double* h) const {
  return detail::liggghts_contact(n, overlap, v_rel, kn_, kt_, gamma_n_ * m_eff, limit_force_, step.friction, wall, step.dt,
                                  0.5 * kn_ * overlap * overlap, h);
}

}  // namespace clump2d
