// hertz_mindlin: Hertz normal force and Mindlin's (no-slip) tangential stiffness between the
// elements taken as spheres, term by term YADE's Ip2_FrictMat_FrictMat_MindlinPhys +
// Law2_ScGeom_MindlinPhys_Mindlin (YADE 2023.02a, pkg/dem/HertzMindlin.cpp; no damping, no
// adhesion, no moments), so that validation/yade cross-checks it. LIGGGHTS: gran model hertz
// tangential history differs in its shear stiffness (8 G* sqrt(R* delta)) and its shear history
// (a displacement, projected, not rotated).
//
// The 2-D slab: each element is a sphere of its radius in a slab of thickness t ([scene]
// thickness), one per element, and the force per unit thickness is the sphere contact's force
// divided by t (N/m). YADE's slab of the same t gives t times these forces on t times these masses:
// the same motion.
//
// Per element pair (a < b; YADE's body 1 = a; the one material of the law):
//   moduli      E* = E / (2 (1 - nu^2)) (YADE: Ea Eb / ((1 - Va^2) Eb + (1 - Vb^2) Ea)),
//               G = E / (2 (1 + nu)), R = r_a r_b / (r_a + r_b)
//   normal      Fn = kno delta^(3/2) / t, kno = 4/3 E* sqrt(R)  (never attractive)
//   shear       ks = kso sqrt(delta) / t, kso = 2 sqrt(4 R) G / (2 - nu); the shear-force vector S
//               (history: shear_x, shear_y, the force on b, and the last normal) turned with the
//               normal as ScGeom::rotate, then S -= ks dt v_t with YADE's incident velocity
//               (preventGranularRatcheting: as yade_cundall_strack's avoid_granular_ratcheting)
//   Coulomb     |S| <= mu Fn by rescaling the vector
//   force       Fn n + S on b at the contact point (r - delta/2 from each centre), the opposite on a
// Walls: the same law with a fixed normal, R = r / 2 (YADE takes both radii from the sphere when
// the other body has none: refR1 <= 0) and wall_mu (plugin/coulomb_friction.hpp: a stage's
// friction override leaves it); not cross-checked against YADE.
// Energy: elastic 2/5 kno delta^(5/2) / t + |S|^2 / (2 ks). The shear part is exact for a
// constant overlap only (ks changes with delta, as in YADE's incremental shear); the slip work is
// YADE's (force carried x slip).
// Timestep and servo: the stiffness they read (kn(), ks()) is the tangent one, 3/2 kno sqrt(delta)
// / t and ks, of the largest elements at delta = reference_overlap x their radius.
#pragma once

#include <cmath>
#include <type_traits>
#include <vector>

#include "core/params.hpp"
#include "plugin/contact_law.hpp"
#include "plugin/coulomb_friction.hpp"
#include "plugin/yade_cundall_strack.hpp"

namespace clump2d {

struct HertzMindlinKernel : YadeContactRules {
  static constexpr const char* kType = "hertz_mindlin";
  static constexpr bool kFusesDashpot = false;
  static std::vector<ParamSpec> param_specs();
  // The shear-force vector on b (N/m) and the normal of the last evaluation, as yade_cundall_strack.
  static std::vector<HistorySlot> history_slots() { return YadeCundallStrackKernel::history_slots(); }
  explicit HertzMindlinKernel(const ParamValues& p);
  // The reference stiffness for the timestep and the servo needs the largest element (setup).
  void setup(const Scene& scene);
  double kn() const { return kn_ref_; }
  double ks() const { return ks_ref_; }

  struct Step {
    double dt;                 // s
    FrictionInForce friction;  // this step's (a protocol stage may override the element pairs' mu)
    double inv_thickness;      // 1/m: sphere forces (N) to forces per unit thickness (N/m)
  };
  Step prepare(const Scene& scene, double friction_override) const;
  double slip_limit(const Step& step, double fn, bool wall) const {
    return step.friction.limit(fn > 0.0 ? fn : 0.0, wall);
  }
  template <class V>
  CLUMP2D_HOT_INLINE ContactForce pair(V, const Step& step, const Scene& scene, const PairFrame& f, const PairKey& key, double* h) const;
  template <class V>
  CLUMP2D_HOT_INLINE ContactForce wall(V, const Step& step, const Scene& scene, const WallFrame& f, const WallPair& p, double* h) const;

 private:
  // Normal force and shear stiffness of one contact of equivalent radius R at overlap delta, per
  // unit thickness, and the elastic energy of its normal spring.
  struct Hertz {
    double fn, ks, normal_energy;
  };
  CLUMP2D_HOT_INLINE Hertz hertz(double R, double delta, double inv_t) const {
    const double sqrt_r = std::sqrt(R), sqrt_d = std::sqrt(delta);
    const double kno = (4.0 / 3.0) * e_star_ * sqrt_r;
    const double kso = 2.0 * (2.0 * sqrt_r) * g_ / (2.0 - nu_);  // YADE: 2 sqrt(4 R) G / (2 - V)
    const double fn = kno * delta * sqrt_d;                      // kno delta^1.5
    return {fn * inv_t, kso * sqrt_d * inv_t, 0.4 * fn * delta * inv_t};
  }
  CLUMP2D_HOT_INLINE ContactForce finish(const Hertz& hz, Vec2 shear, const FrictionInForce& friction, bool wall, Vec2 n, Vec2 t,
                                         double* h) const;

  double e_star_, g_, nu_;
  CoulombFriction friction_;
  double reference_overlap_;
  bool avoid_ratcheting_;
  double kn_ref_ = 0.0, ks_ref_ = 0.0;
};

using HertzMindlin = ContactLaw<HertzMindlinKernel>;

template <class V>
CLUMP2D_HOT_INLINE ContactForce HertzMindlinKernel::pair(V, const Step& step, const Scene& scene, const PairFrame& f,
                                                         const PairKey& key, double* h) const {
  // ScGeom's rotation and incident velocity (preventGranularRatcheting), as yade_cundall_strack.
  const detail::ScGeomShear g = detail::scgeom_shear(scene, f, key, h, avoid_ratcheting_);
  const double ra = scene.elements.radius[key.a], rb = scene.elements.radius[key.b];
  const Hertz hz = hertz(ra * rb / (ra + rb), std::max(f.overlap, 0.0), step.inv_thickness);
  const Vec2 shear = g.shear - (hz.ks * step.dt) * g.vt;
  h[2] = f.n.x;
  h[3] = f.n.y;
  return finish(hz, shear, step.friction, false, f.n, f.t, h);
}

template <class V>
CLUMP2D_HOT_INLINE ContactForce HertzMindlinKernel::wall(V, const Step& step, const Scene& scene, const WallFrame& f,
                                                         const WallPair& p, double* h) const {
  Vec2 shear = p.touching ? Vec2{h[0], h[1]} : Vec2{0.0, 0.0};
  const Hertz hz = hertz(0.5 * scene.elements.radius[p.element], std::max(f.overlap, 0.0), step.inv_thickness);
  const Vec2 vt = f.v_rel - dot(f.v_rel, f.n) * f.n;
  shear = shear - (hz.ks * step.dt) * vt;
  return finish(hz, shear, step.friction, true, f.n, f.t, h);
}

CLUMP2D_HOT_INLINE ContactForce HertzMindlinKernel::finish(const Hertz& hz, Vec2 shear, const FrictionInForce& friction, bool wall,
                                                           Vec2 n, Vec2 t, double* h) const {
  ContactForce r;
  // At delta = 0 the shear stiffness is 0: no slip work can be booked as force x slip / ks.
  r.dissipated = hz.ks > 0.0 ? detail::coulomb_rescale(shear, friction.limit(hz.fn, wall), hz.ks) : 0.0;
  if (!(hz.ks > 0.0)) shear = {0.0, 0.0};
  h[0] = shear.x;
  h[1] = shear.y;
  r.normal_force = hz.fn;
  r.shear_force = dot(shear, t);
  r.elastic = hz.normal_energy + (hz.ks > 0.0 ? 0.5 * dot(shear, shear) / hz.ks : 0.0);
  r.force = hz.fn * n + shear;
  return r;
}

}  // namespace clump2d
