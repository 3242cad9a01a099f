// yade_cundall_strack: term-by-term twin of YADE's Ig2_Sphere_Sphere_ScGeom +
// Ip2_FrictMat_FrictMat_FrictPhys(kn, ks) + Law2_ScGeom_FrictPhys_CundallStrack (YADE 2023.02a,
// pkg/dem/ScGeom.cpp, Ig2_Sphere_Sphere_ScGeom.cpp, ElasticContactLaw.cpp), for the cross-check
// in validation/yade. LIGGGHTS: none (see linear_spring for the hooke/stiffness counterpart).
//
// Per element pair (a < b; YADE's body 1 = a, body 2 = b; forces per unit thickness, N/m):
//   geometry    n = (x_b + image - x_a)/d, delta = r_a + r_b - d; contact point at r_a - delta/2 from
//               a along n. A contact forms when delta >= 0 and is erased (history lost) when delta < 0.
//   normal      Fn = kn * delta (never attractive).
//   rotation    the shear-force vector S (ElementPair::shear_x/shear_y, world frame, the force on b)
//               is turned as ScGeom::rotate does: S -= S x (n_old x n) (first order: not
//               norm-preserving, and S drifts out of the tangent plane at third order, as in YADE);
//               the twist term S x (dt/2 (n . (w_a + w_b)) n) is zero in 2-D (spins along z).
//   increment   dS = -ks * dt * (v_rel - (v_rel . n) n), with YADE's default
//               avoidGranularRatcheting: v_rel = alpha (v_b - v_a + L image) - (w_b r_b + w_a r_a) perp(n),
//               alpha = (r_a + r_b)/d, v_a, v_b the velocities of the element *centres* (grain
//               velocity + spin x centre offset, plus the affine field L x in a periodic cell);
//               with avoid_granular_ratcheting = false, the velocity of the material points at the
//               contact point (as linear_spring).
//   Coulomb     |S| <= mu Fn by rescaling the vector: S *= mu Fn / |S|.
//   force       Fn n + S on b at the contact point, the opposite on a (YADE's sphericalBodies torque
//               (r - delta/2) n x F about the element centre, summed onto the clump centroid).
//   timing      the law sees positions at t and velocities at t - dt/2, as YADE's InteractionLoop
//               before NewtonIntegrator.
// Walls: the same law with a fixed normal (no rotation term), contact-point velocities and wall_mu
// (plugin/coulomb_friction.hpp: a stage's friction override leaves it); not cross-checked against
// YADE (the YADE mapping uses no walls).
#pragma once

#include <cmath>
#include <type_traits>
#include <vector>

#include "core/params.hpp"
#include "plugin/contact_law.hpp"
#include "plugin/coulomb_friction.hpp"

namespace clump2d {

// What YADE's laws share, whatever their force model: the contact exists from (r_a + r_b)^2 - d^2
// >= 0 (Ig2_Sphere_Sphere_ScGeom) and is erased, its history lost with no energy booked, when
// delta < 0; one pass variant. The YADE twins (yade_cundall_strack, hertz_mindlin) take them.
struct YadeContactRules {
  static constexpr bool kTouchAtContact = true;  // YADE: d^2 <= (r_a + r_b)^2
  template <class F>
  void dispatch(F&& f) const {
    f(std::false_type{});
  }
  template <class V>
  CLUMP2D_HOT_INLINE static bool in_contact(V, double d2, double reach2, bool) {
    return !(d2 > reach2);
  }
  template <class V>
  CLUMP2D_HOT_INLINE static bool wall_in_contact(V, double distance, double radius, bool) {
    return !(distance > radius);
  }
  template <class V>
  CLUMP2D_HOT_INLINE double end(V, double* h) const {
    h[0] = h[1] = 0.0;
    return 0.0;
  }
};

struct YadeCundallStrackKernel : YadeContactRules {
  static constexpr const char* kType = "yade_cundall_strack";
  static constexpr bool kFusesDashpot = false;    // a separate pass, as YADE's own order
  static std::vector<ParamSpec> param_specs();
  // The shear-force vector on b (N/m) and the normal of the last evaluation: both flip with a pair.
  static std::vector<HistorySlot> history_slots() {
    return {{"shear_x", HistoryFlip::negate, "N/m"}, {"shear_y", HistoryFlip::negate, "N/m"},
            {"normal_x", HistoryFlip::negate, "-"}, {"normal_y", HistoryFlip::negate, "-"}};
  }
  explicit YadeCundallStrackKernel(const ParamValues& p);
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
    return step.friction.limit(fn > 0.0 ? fn : 0.0, wall);
  }
  template <class V>
  CLUMP2D_HOT_INLINE ContactForce pair(V, const Step& step, const Scene& scene, const PairFrame& f, const PairKey& key, double* h) const;
  template <class V>
  CLUMP2D_HOT_INLINE ContactForce wall(V, const Step& step, const Scene& scene, const WallFrame& f, const WallPair& p, double* h) const;

 private:
  double kn_, ks_;
  CoulombFriction friction_;
  bool avoid_ratcheting_;
};

using YadeCundallStrack = ContactLaw<YadeCundallStrackKernel>;

namespace detail {
// Coulomb by rescaling, as Law2_ScGeom_FrictPhys_CundallStrack: a shear-force vector longer than
// max_fs is scaled back onto the limit, and the slip work is YADE's plasticDissipation, force
// carried x slip, |S| (|S_trial| - |S|) / ks. Returns that work (J/m). Shared by element pairs and
// element-wall pairs.
inline double coulomb_rescale(Vec2& shear, double max_fs, double ks) {
  const double s2 = dot(shear, shear);
  if (s2 <= max_fs * max_fs) return 0.0;
  const double ratio = max_fs / std::sqrt(s2);
  const double work = max_fs * (std::sqrt(s2) - max_fs) / ks;
  shear = ratio * shear;
  return work;
}
}  // namespace detail

namespace detail {
// ScGeom's part of a YADE law on an element pair (h: the law's shear_x, shear_y, normal_x,
// normal_y): the shear-force vector of the last step turned with the normal (ScGeom::rotate:
// S -= S x (n_old x n)), zero for a new contact, and the tangential relative velocity
// (ScGeom::getIncidentVel; avoid_ratcheting: YADE's avoidGranularRatcheting form). Shared by the
// YADE twins.
struct ScGeomShear {
  Vec2 shear, vt;
};
CLUMP2D_HOT_INLINE ScGeomShear scgeom_shear(const Scene& scene, const PairFrame& f, const PairKey& key, const double* h,
                                            bool avoid_ratcheting) {
  const auto& el = scene.elements;
  const auto& gr = scene.grains;
  const auto& radius = el.radius;
  Vec2 shear{h[0], h[1]};
  if (!key.touching) {
    shear = {0.0, 0.0};
  } else {
    const double s = h[2] * f.n.y - h[3] * f.n.x;
    shear = {shear.x - s * shear.y, shear.y + s * shear.x};
  }
  Vec2 v_rel;
  if (avoid_ratcheting) {
    const int ga = f.grain_a, gb = f.grain_b;
    const Vec2 oa{el.wx[key.a] - gr.x[ga], el.wy[key.a] - gr.y[ga]};
    const Vec2 ob{el.wx[key.b] - gr.x[gb], el.wy[key.b] - gr.y[gb]};
    const Vec2 va = Vec2{gr.vx[ga], gr.vy[ga]} + spin_cross(gr.omega[ga], oa);
    const Vec2 vb = Vec2{gr.vx[gb], gr.vy[gb]} + spin_cross(gr.omega[gb], ob);
    Vec2 dv = vb - va;
    if (scene.cell.periodic) dv = dv + scene.cell.velocity_gradient * f.branch;
    const double alpha = (radius[key.a] + radius[key.b]) / f.distance;
    v_rel = alpha * dv - (gr.omega[gb] * radius[key.b] + gr.omega[ga] * radius[key.a]) * f.t;
  } else {
    v_rel = f.v_rel;
  }
  return {shear, v_rel - dot(v_rel, f.n) * f.n};
}
}  // namespace detail

template <class V>
CLUMP2D_HOT_INLINE ContactForce YadeCundallStrackKernel::pair(V, const Step& step, const Scene& scene, const PairFrame& f,
                                           const PairKey& key, double* h) const {
  // h: shear_x, shear_y (N/m), normal_x, normal_y.
  const detail::ScGeomShear g = detail::scgeom_shear(scene, f, key, h, avoid_ratcheting_);
  Vec2 shear = g.shear - (ks_ * step.dt) * g.vt;
  const double fn = kn_ * std::max(f.overlap, 0.0);
  ContactForce r;
  r.dissipated = detail::coulomb_rescale(shear, step.friction.limit(fn, false), ks_);
  h[0] = shear.x;
  h[1] = shear.y;
  h[2] = f.n.x;
  h[3] = f.n.y;
  r.normal_force = fn;
  r.shear_force = dot(shear, f.t);
  r.elastic = 0.5 * fn * fn / kn_ + 0.5 * dot(shear, shear) / ks_;
  r.force = fn * f.n + shear;
  return r;
}

template <class V>
CLUMP2D_HOT_INLINE ContactForce YadeCundallStrackKernel::wall(V, const Step& step, const Scene&, const WallFrame& f, const WallPair& p,
                                           double* h) const {
  // A fixed normal (no rotation term) and contact-point velocities.
  Vec2 shear = p.touching ? Vec2{h[0], h[1]} : Vec2{0.0, 0.0};
  const Vec2 vt = f.v_rel - dot(f.v_rel, f.n) * f.n;
  shear = shear - (ks_ * step.dt) * vt;
  const double fn = kn_ * std::max(f.overlap, 0.0);
  ContactForce r;
  r.dissipated = detail::coulomb_rescale(shear, step.friction.limit(fn, true), ks_);
  h[0] = shear.x;
  h[1] = shear.y;
  r.normal_force = fn;
  r.shear_force = dot(shear, f.t);
  r.elastic = 0.5 * fn * fn / kn_ + 0.5 * dot(shear, shear) / ks_;
  r.force = fn * f.n + shear;
  return r;
}

}  // namespace clump2d
