// ContactLaw<Kernel>: a contact law is its Kernel (the force model of one contact and its
// parameters); this template owns what every law shares: the element-pair pass (pair_loop.hpp),
// the end of a contact, the element-wall loop, the energy ledger, the servo's stiffness sums (only
// when a protocol asks: Scene::axis_sums_requested) and the fusion of a contact_dashpot listed
// directly after the law (for a kernel that allows it). Adding a law is a kernel in its file pair
// and a registry row.
//
// A Kernel is a ContactKernel (plugin/contact_kernel.hpp: the requirements, as concepts; see
// linear_spring.hpp for one). Its history row h is its own slots (history_slots) of the contact's
// row; `prepare` gives the step's constants (dt, the friction in force: friction_override >= 0
// replaces the element pairs' mu, plugin/coulomb_friction.hpp); `dispatch` calls its argument
// with the tag type of this step's pass variant (e.g. cohesive or not). A reference engine's twins
// inherit the contact rules they share (YadeContactRules, LiggghtsContactRules: kTouchAtContact,
// dispatch, in_contact, wall_in_contact, end).
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/contact_kinematics.hpp"
#include "core/contact_model.hpp"
#include "core/engine.hpp"
#include "core/input_error.hpp"
#include "core/scene.hpp"
#include "core/state_io.hpp"
#include "plugin/contact_dashpot.hpp"
#include "plugin/contact_kernel.hpp"
#include "plugin/pair_loop.hpp"
#include "plugin/rolling_resistance.hpp"

namespace clump2d {

template <ContactKernel Kernel>
class ContactLaw final : public Engine, public ContactModel, public RollingHost {
 public:
  explicit ContactLaw(ParamValues p) : Engine(std::move(p)), kernel_(params_) {}
  static std::vector<ParamSpec> param_specs() { return Kernel::param_specs(); }
  const char* type() const override { return Kernel::kType; }
  std::vector<HistorySlot> history_slots() const override { return Kernel::history_slots(); }
  const Kernel& kernel() const { return kernel_; }
  double slip_limit(const Scene& scene, double normal_force, bool wall) const override {
    return kernel_.slip_limit(kernel_.prepare(scene, friction_override_), normal_force, wall);
  }

  void override_friction(double mu) override { friction_override_ = mu; }
  // The friction in force survives a checkpoint with the law, whatever order the engines' setup and
  // load come in (the protocol that set it sets it again at its setup, to the same value).
  void save_state(StateWriter& w) const override { w.f64(friction_override_); }
  void load_state(StateReader& r) override {
    const double mu = r.f64();
    if (!std::isfinite(mu)) throw InputError(r.origin(), "", std::string(Kernel::kType) + ": friction override is not finite");
    friction_override_ = mu;
  }

  void setup(Scene& scene) override {
    // A kernel whose stiffness depends on the scene (a nonlinear law's reference stiffness) reads it here.
    if constexpr (requires { kernel_.setup(scene); }) kernel_.setup(scene);
    scene.stiffness.kn = std::max(scene.stiffness.kn, kernel_.kn());
    scene.stiffness.ks = std::max(scene.stiffness.ks, kernel_.ks());
    // A contact_dashpot listed directly after the law sees the same grains (no engine in between
    // moves them) and the pairs this pass marks touching: its element-pair dashpots are evaluated
    // here, on the frame the spring has just computed (contact_dashpot.hpp, "Fusion").
    fused_ = nullptr;
    if constexpr (Kernel::kFusesDashpot)
      for (std::size_t i = 0; i + 1 < scene.engines.size(); ++i)
        if (scene.engines[i].get() == this) {
          auto* next = dynamic_cast<ContactDashpot*>(scene.engines[i + 1].get());
          if (next && next->fusable()) fused_ = next;
        }
    if (fused_) fused_->set_fused(true);
    rolling_ = nullptr;  // a rolling_resistance listed after this law attaches itself at its setup
  }

  void step(Scene& scene) override {
    kernel_.dispatch([&](auto variant) {
      static_assert(ContactKernelVariant<Kernel, decltype(variant)>, "the kernel lacks a member for a variant its dispatch passes");
      const bool sums = scene.axis_sums_requested;
      if (fused_) {
        if (sums) run_rolling<true, true>(scene, variant);
        else run_rolling<true, false>(scene, variant);
      } else {
        if (sums) run_rolling<false, true>(scene, variant);
        else run_rolling<false, false>(scene, variant);
      }
    });
  }

  // rolling_resistance listed after this law (its setup attaches it): its moments run in this
  // law's pass, as the contacts' couples.
  void attach_rolling(const RollingResistance* rolling) override { rolling_ = rolling; }

 private:
  template <bool Damped, bool AxisSums, class V>
  void run_rolling(Scene& scene, V variant) {
    if (rolling_) run<Damped, AxisSums, true>(scene, variant);
    else run<Damped, AxisSums, false>(scene, variant);
  }

  // One step of the law: the element-pair pass, then the wall contacts, then the couples
  // (Rolling: the rolling moments, added after every force as rolling_resistance's own pass did).
  template <bool Damped, bool AxisSums, bool Rolling, class V>
  void run(Scene& scene, V variant) {
    const typename Kernel::Step step = kernel_.prepare(scene, friction_override_);
    RollingMoment rolling;
    if constexpr (Rolling) rolling = rolling_->moment(scene);
    couples_.clear();
    PairTotals totals;
    totals.max_overlap = scene.max_overlap_ratio;
    totals.couples = &couples_;
    pair_pass<Damped, AxisSums, Rolling>(scene, variant, step, rolling, totals);
    if constexpr (AxisSums) {
      scene.axis_stiffness_sum = scene.axis_stiffness_sum + totals.stiffness;
      if constexpr (Damped) scene.axis_viscosity_sum = scene.axis_viscosity_sum + totals.viscosity;
    }
    wall_pass<Rolling>(scene, variant, step, rolling, totals);
    scene.energy.friction_dissipation += totals.dissipated;
    scene.energy.dashpot_dissipation += totals.damped;
    scene.elastic_energy += totals.elastic;
    scene.max_overlap_ratio = totals.max_overlap;
    if constexpr (Rolling) {
      add_couples(scene, couples_);
      scene.elastic_energy += totals.couple_elastic;
      scene.energy.friction_dissipation += totals.couple_dissipated;
    }
  }

  template <bool Damped, bool AxisSums, bool Rolling, class V>
  void pair_pass(Scene& scene, V variant, const typename Kernel::Step& step, const RollingMoment& rolling, PairTotals& totals) {
    const auto& radius = scene.elements.radius;
    const auto& omega = scene.grains.omega;
    // A copy on the stack: the kernel's constants stay in registers across the pass (through
    // `this` the compiler must reload them after every store to a pair record, which may alias).
    const Kernel k = kernel_;
    const double kn = k.kn(), ks = k.ks();
    const std::size_t offset = history_offset_;
    DashpotCoefficients dashpot;
    if constexpr (Damped) dashpot = fused_->coefficients(scene);

    // One pair: reads grains and elements, writes only its own record and history (run_pair_pass
    // may call it from several threads).
    run_pair_pass<AxisSums, Rolling>(scene, scratch_, totals, [&](const PairKey& key) CLUMP2D_PAIR_KERNEL {
      // Active: overlapping (touching the contact radius with kTouchAtContact), or touching at the
      // last step (a contact to end, or a cohesive bond).
      return overlapping_or_touching<Kernel::kTouchAtContact>(scene, key);
    },
        [&](PairKey& key, ElementPair& p, double* history, PairContribution& c, double& max_overlap) CLUMP2D_PAIR_KERNEL {
      double* const h = history + offset;
      Vec2 image;
      const Vec2 sep = pair_separation(scene, key, image);
      const double reach = radius[key.a] + radius[key.b];
      const double d2 = dot(sep, sep);
      if (!Kernel::in_contact(variant, d2, reach * reach, key.touching != 0)) {
        // Most candidates are apart: their record is not read, and written only when a contact just
        // ended, so the pass over the Verlet list streams the keys alone for them.
        if (key.touching) {
          c.dissipated = k.end(variant, h);
          key.touching = p.touching = 0;
          p.normal_force = p.shear_force = 0.0;
        }
        return;
      }
      const PairFrame f = pair_frame(scene, key, sep, image, std::sqrt(d2));
      ContactForce r = k.pair(variant, step, scene, f, key, h);
      if (r.broken) {
        c.dissipated = r.dissipated;
        key.touching = p.touching = 0;
        p.normal_force = p.shear_force = 0.0;
        return;
      }
      if constexpr (Rolling) {
        const double ra = radius[key.a], rb = radius[key.b];
        const RollingMoment::Result m = rolling.contact(history, key.touching != 0, omega[f.grain_b] - omega[f.grain_a],
                                                        ra * rb / (ra + rb), r.normal_force);
        r.couple += m.couple;
        c.couple_elastic = m.elastic;
        c.couple_dissipated = m.dissipated;
      }
      key.touching = p.touching = 1;
      p.normal_force = r.normal_force;
      p.shear_force = r.shear_force;
      c.elastic = r.elastic;
      c.dissipated = r.dissipated;
      c.damped = r.damped;
      c.couple = r.couple;
      max_overlap = std::max(max_overlap, f.overlap / std::min(radius[key.a], radius[key.b]));
      if constexpr (AxisSums) c.stiffness = pair_axis_stiffness(f, kn, ks);
      Vec2 force = r.force;
      if constexpr (Damped) {
        Vec2 viscous;
        if (dashpot_pair(scene, dashpot, f, r.dashpot_fn, viscous, c.damped, c.viscosity)) force = force + viscous;
      }
      set_pair_force(c, f, force);
    });
  }

  // The element-wall contacts, serial (a few per wall grain).
  template <bool Rolling, class V>
  void wall_pass(Scene& scene, V variant, const typename Kernel::Step& step, const RollingMoment& rolling, PairTotals& t) {
    const auto& radius = scene.elements.radius;
    const std::size_t offset = history_offset_;
    scene.ensure_pair_keys();  // also checks the wall pairs' history rows
    for (std::size_t w = 0; w < scene.wall_pairs.size(); ++w) {
      WallPair& p = scene.wall_pairs[w];
      double* const row = scene.wall_pair_history_row(w);
      double* const h = row + offset;
      const double distance = wall_gap(scene, p);
      const double r = radius[p.element];
      if (!Kernel::wall_in_contact(variant, distance, r, p.touching != 0)) {
        if (p.touching) t.dissipated += kernel_.end(variant, h);
        p.touching = 0;
        p.normal_force = p.shear_force = 0.0;
        continue;
      }
      const WallFrame f = wall_frame(scene, p, distance);
      ContactForce c = kernel_.wall(variant, step, scene, f, p, h);
      if (c.broken) {
        t.dissipated += c.dissipated;
        p.touching = 0;
        p.normal_force = p.shear_force = 0.0;
        continue;
      }
      if constexpr (Rolling) {
        const RollingMoment::Result m = rolling.contact(row, p.touching != 0, scene.grains.omega[f.grain], r, c.normal_force);
        c.couple += m.couple;
        t.couple_elastic += m.elastic;
        t.couple_dissipated += m.dissipated;
        couples_.push_back({-1, f.grain, c.couple});
      }
      p.touching = 1;
      p.normal_force = c.normal_force;
      p.shear_force = c.shear_force;
      t.elastic += c.elastic;
      t.dissipated += c.dissipated;
      t.damped += c.damped;
      t.max_overlap = std::max(t.max_overlap, f.overlap / r);
      apply_wall_force(scene, f, p.wall, c.force);
    }
  }

  Kernel kernel_;
  // Coulomb coefficient a protocol stage sets in place of the kernel's own (override_friction);
  // -1 = the kernel's mu.
  double friction_override_ = -1.0;
  // The contact_dashpot listed directly after this law, whose element-pair dashpots this law's
  // pass evaluates (ContactDashpot::set_fused; null = none, or fuse = false).
  ContactDashpot* fused_ = nullptr;
  PairPassScratch scratch_;  // the pair pass's per-thread active lists and contributions (pair_loop.hpp)
  // rolling_resistance, when listed after this law (attach_rolling; null = none).
  const RollingResistance* rolling_ = nullptr;
  std::vector<GrainCouple> couples_;  // this step's couples, pairs then walls (capacity kept)
};

}  // namespace clump2d
