// liggghts_hertz: term-by-term twin of LIGGGHTS 3.8's
//   pair_style gran model hertz tangential history limitForce on tangential_damping off
// (src/normal_model_hertz.h, tangential_model_history.h, global_properties.cpp), for the
// cross-check in validation/liggghts. YADE: hertz_mindlin (Mindlin's shear stiffness, rotated shear
// force) is the YADE counterpart, not this one.
//
// Per element pair (LIGGGHTS' atom i = element b, j = element a, en = n from a to b), with one
// material (Y, nu, e):
//   moduli      Y* = 1 / (2 (1 - nu^2) / Y), G* = 1 / (4 (2 - nu) (1 + nu) / Y),
//               beta = ln e / sqrt(ln^2 e + pi^2), R = r_a r_b / (r_a + r_b) (a wall: R = r)
//   normal      sqrtval = sqrt(R delta); kn = 4/3 Y* sqrtval, Sn = 2 Y* sqrtval;
//               Fn = kn delta - gamma_n vn, gamma_n = -2 sqrt(5/6) beta sqrt(Sn m_eff), m_eff the
//               grains' (fix rigid's mass_rigid); limitForce: Fn < 0 -> 0
//   tangential  kt = 8 G* sqrtval; LIGGGHTS' history model as liggghts_hooke_stiffness (s += vt dt,
//               projected; Ft = -kt s truncated at mu |Fn|); no tangential damping
//   velocity    as liggghts_hooke_stiffness (contact-point velocities; no affine part in a
//               periodic cell unless affine_velocity)
// The 2-D slab: forces per unit thickness are those of spheres in a slab of thickness t divided by
// t, i.e. LIGGGHTS' numbers with the per-unit-thickness masses and youngsModulus Y / t (the mapping
// validation/liggghts/run_case.py writes).
// Energy: elastic 2/5 kn delta^2 + kt |s|^2 / 2 (the shear part exact at constant delta only); slip
// and the normal dashpot's work as liggghts_hooke_stiffness.
// Timestep and servo: the tangent stiffness 3/2 kn and kt of the largest elements at delta =
// reference_overlap x their radius (as hertz_mindlin).
#pragma once

#include <cmath>
#include <type_traits>
#include <vector>

#include "core/params.hpp"
#include "plugin/contact_law.hpp"
#include "plugin/coulomb_friction.hpp"
#include "plugin/liggghts_hooke_stiffness.hpp"

namespace clump2d {

struct LiggghtsHertzKernel : LiggghtsContactRules {
  static constexpr const char* kType = "liggghts_hertz";
  static constexpr bool kFusesDashpot = false;    // its damping is its own normal term
  static std::vector<ParamSpec> param_specs();
  static std::vector<HistorySlot> history_slots() { return LiggghtsHookeStiffnessKernel::history_slots(); }
  explicit LiggghtsHertzKernel(const ParamValues& p);
  void setup(const Scene& scene);
  double kn() const { return kn_ref_; }
  double ks() const { return kt_ref_; }

  struct Step {
    double dt;                 // s
    FrictionInForce friction;  // this step's (a protocol stage may override the element pairs' mu; walls keep wall_mu)
    bool remove_affine;
    double y_star, g_star;  // Pa / m: the moduli per unit thickness (Y* / t, G* / t)
  };
  Step prepare(const Scene& scene, double friction_override) const;
  double slip_limit(const Step& step, double fn, bool wall) const { return step.friction.limit(std::fabs(fn), wall); }
  template <class V>
  CLUMP2D_HOT_INLINE ContactForce pair(V, const Step& step, const Scene& scene, const PairFrame& f, const PairKey& key, double* h) const {
    Vec2 v_rel = f.v_rel;
    if (step.remove_affine) v_rel = v_rel - scene.cell.velocity_gradient * f.branch;
    const double ma = scene.grains.mass[f.grain_a], mb = scene.grains.mass[f.grain_b];
    const double ra = scene.elements.radius[key.a], rb = scene.elements.radius[key.b];
    return contact(step, f.n, f.overlap, v_rel, ra * rb / (ra + rb), ma * mb / (ma + mb), false, h);
  }
  template <class V>
  CLUMP2D_HOT_INLINE ContactForce wall(V, const Step& step, const Scene& scene, const WallFrame& f, const WallPair& p, double* h) const {
    return contact(step, f.n, f.overlap, f.v_rel, scene.elements.radius[p.element], scene.grains.mass[f.grain], true, h);
  }

 private:
  CLUMP2D_HOT_INLINE ContactForce contact(const Step& step, Vec2 n, double overlap, Vec2 v_rel, double reff, double m_eff,
                                          bool wall, double* h) const {
    const double sqrtval = std::sqrt(reff * overlap);
    const double sn = 2.0 * step.y_star * sqrtval;
    const double kn = 4.0 / 3.0 * step.y_star * sqrtval;
    const double kt = 8.0 * step.g_star * sqrtval;
    constexpr double kSqrtFiveOverSix = 0.91287092917527685576161630466800355658790782499663875;
    const double gamma_n = -2.0 * kSqrtFiveOverSix * beta_ * std::sqrt(sn * m_eff);
    return detail::liggghts_contact(n, overlap, v_rel, kn, kt, gamma_n, true, step.friction, wall, step.dt,
                                    0.4 * kn * overlap * overlap, h);
  }

  double y_star_, g_star_, beta_;
  CoulombFriction friction_;
  double reference_overlap_;
  bool affine_velocity_;
  double kn_ref_ = 0.0, kt_ref_ = 0.0;
};

using LiggghtsHertz = ContactLaw<LiggghtsHertzKernel>;

}  // namespace clump2d
