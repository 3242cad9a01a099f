// linear_spring: the native contact law (Cundall & Strack 1979, as in BALL/DISC), between elements
// of different grains and between elements and walls.
// YADE: Law2_ScGeom_FrictPhys_CundallStrack (see yade_cundall_strack for the term-by-term twin);
// LIGGGHTS: pair_style gran model hooke/stiffness tangential history (see liggghts_hooke_stiffness).
//
// Per contact, each step (forces per unit thickness, N/m; stiffnesses N/m per m = N/m^2):
//   normal      Fn = kn * delta  (delta = overlap, m); never attractive without cohesion.
//   tangential  the spring is one scalar Fs along t = perp(n), carried by the contact frame: when the
//               normal turns, the spring turns with it exactly (no first-order rotation error, no
//               drift out of the tangent plane, which in 2-D has one direction only).
//               Fs <- Fs - ks * (v_rel . t) * dt, with v_rel the relative velocity of the two
//               material points at the contact point c (grain spins about their centroids).
//   Coulomb     |Fs| <= mu * Fn + cohesion; beyond it Fs is set to the limit with its sign. The
//               friction dissipation is the force carried times the slip, limit * (|Fs_trial| -
//               limit) / ks (YADE's plasticDissipation): zero when mu = 0, where no tangential
//               force ever acts (the spring energy of a trial force that never acted is not work).
//   lever arm   force applied at c, at r - delta/2 from each element centre along n; torque on the
//               grain = (c - centroid) x F.
//   cohesion    (only when the key is given) a contact once formed carries tension up to
//               `cohesion` N/m and then breaks; a broken contact re-forms only on overlap.
//   walls       the same law with wall_mu (default mu); walls have infinite mass.
//   friction    mu, wall_mu and cohesion are plugin/coulomb_friction.hpp's: a protocol stage's
//               friction replaces mu for element pairs, never wall_mu.
#pragma once

#include <cmath>
#include <type_traits>
#include <vector>

#include "core/params.hpp"
#include "plugin/contact_law.hpp"
#include "plugin/coulomb_friction.hpp"

namespace clump2d {

struct LinearSpringKernel {
  static constexpr const char* kType = "linear_spring";
  static constexpr bool kTouchAtContact = false;
  static constexpr bool kFusesDashpot = true;
  static std::vector<ParamSpec> param_specs();
  // The shear spring, a scalar along t (turned round, the force on the new b and t both flip).
  static std::vector<HistorySlot> history_slots() { return {{"shear", HistoryFlip::keep, "N/m"}}; }
  explicit LinearSpringKernel(const ParamValues& p);
  double kn() const { return kn_; }
  double ks() const { return ks_; }

  struct Step {
    double dt;                 // s
    FrictionInForce friction;  // this step's (a protocol stage may override the element pairs' mu)
  };
  Step prepare(const Scene& scene, double friction_override) const;
  // |Fs| at which an element pair (a wall contact) with normal force fn (N/m) slides
  // (ContactLaw::slip_limit).
  double slip_limit(const Step& step, double fn, bool wall) const {
    // As contact(): cohesion is 0 unless given.
    return step.friction.limit(fn > 0.0 ? fn : 0.0, wall);
  }
  // The pass in two variants: with and without cohesion (a bond outlives the overlap).
  template <class F>
  void dispatch(F&& f) const {
    if (friction_.cohesive()) f(std::true_type{});
    else f(std::false_type{});
  }
  template <class V>
  CLUMP2D_HOT_INLINE static bool in_contact(V, double d2, double reach2, bool touching) {
    return d2 < reach2 || (V::value && touching);
  }
  template <class V>
  CLUMP2D_HOT_INLINE static bool wall_in_contact(V, double distance, double radius, bool touching) {
    return !(distance >= radius && !(V::value && touching));
  }
  // The shear spring's energy goes with the contact, no force doing work on it: dissipated.
  template <class V>
  CLUMP2D_HOT_INLINE double end(V, double* h) const {
    const double released = 0.5 * h[0] * h[0] / ks_;
    h[0] = 0.0;
    return released;
  }
  template <class V>
  CLUMP2D_HOT_INLINE ContactForce pair(V cohesive, const Step& step, const Scene& scene, const PairFrame& f, const PairKey& key,
                    double* h) const;
  template <class V>
  CLUMP2D_HOT_INLINE ContactForce wall(V cohesive, const Step& step, const Scene& scene, const WallFrame& f, const WallPair& p,
                    double* h) const;

 private:
  // The spring's contact: normal kn delta, the scalar shear spring incremented and capped; a bond
  // that breaks releases both springs' energy. wall: the wall's friction (else the pair's).
  template <class V>
  CLUMP2D_HOT_INLINE ContactForce contact(V cohesive, const Step& step, double overlap, Vec2 n, Vec2 t, Vec2 v_rel, bool wall,
                                          double* h) const;

  double kn_, ks_;
  CoulombFriction friction_;
};

using LinearSpring = ContactLaw<LinearSpringKernel>;

namespace detail {
// Coulomb limit of the scalar shear spring: caps fs at +-limit and returns the slip work, the slip
// times the force carried averaged over the step (trapezoid, like the work the contact does on the
// grains in the leapfrog ledger): 1/2 (f_{n-1} + f_n) slip. With f_n alone the ledger was first
// order in dt wherever the limit changes (1-4 % in the hard-case biaxial shears). `previous` is the
// spring force of the last step (N/m). Shared by element pairs and element-wall pairs.
inline double coulomb_cap(double& fs, double previous, double limit, double ks) {
  if (std::fabs(fs) <= limit) return 0.0;
  const double prev = std::copysign(1.0, fs) * previous;
  const double work = 0.5 * (limit + prev) * (std::fabs(fs) - limit) / ks;
  fs = std::copysign(limit, fs);
  return work;
}
}  // namespace detail

template <class V>
CLUMP2D_HOT_INLINE ContactForce LinearSpringKernel::contact(V, const Step& step, double overlap, Vec2 n, Vec2 t, Vec2 v_rel,
                                                            bool wall, double* h) const {
  ContactForce r;
  double& shear = h[0];
  const double fn = kn_ * overlap;
  if (V::value && fn < -step.friction.cohesion) {  // the bond breaks: no force from now until it re-forms
    // The springs' energy at this separation (>= c^2 / 2 kn) is released without work: dissipated.
    r.dissipated = 0.5 * fn * fn / kn_ + 0.5 * shear * shear / ks_;
    r.broken = true;
    shear = 0.0;
    return r;
  }
  double fs = shear - ks_ * dot(v_rel, t) * step.dt;
  const double limit = step.friction.limit(std::max(fn, 0.0), wall);
  r.dissipated = detail::coulomb_cap(fs, shear, limit, ks_);
  shear = fs;
  r.normal_force = fn;
  r.shear_force = fs;
  r.dashpot_fn = fn;
  r.elastic = 0.5 * fn * fn / kn_ + 0.5 * fs * fs / ks_;
  r.force = fn * n + fs * t;
  return r;
}

template <class V>
CLUMP2D_HOT_INLINE ContactForce LinearSpringKernel::pair(V cohesive, const Step& step, const Scene&, const PairFrame& f, const PairKey&,
                                      double* h) const {
  return contact(cohesive, step, f.overlap, f.n, f.t, f.v_rel, false, h);
}

template <class V>
CLUMP2D_HOT_INLINE ContactForce LinearSpringKernel::wall(V cohesive, const Step& step, const Scene&, const WallFrame& f, const WallPair&,
                                      double* h) const {
  // The wall is body "a": the element's material point moves by v_rel relative to it, and the
  // tangential force on the element opposes that motion.
  return contact(cohesive, step, f.overlap, f.n, f.t, f.v_rel, true, h);
}

}  // namespace clump2d
