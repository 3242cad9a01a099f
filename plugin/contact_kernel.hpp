// What a contact law's Kernel must provide, as C++20 concepts: ContactLaw<Kernel>
// (plugin/contact_law.hpp) accepts only a ContactKernel, so a kernel that lacks a member, or has it
// with the wrong signature, fails at `ContactLaw<K>` with the one requirement it misses named
// ("the required expression ... is invalid"), not deep inside the pass. linear_spring.hpp is a
// complete example; tests/test_contact_kernel_concept.cpp checks that each law is one and that a
// kernel missing any single requirement is not.
//
// A kernel is a plain struct: no virtual function, one inlined call per contact.
#pragma once

#include <concepts>
#include <type_traits>
#include <vector>

#include "core/contact_kinematics.hpp"
#include "core/math2.hpp"
#include "core/params.hpp"
#include "core/scene.hpp"

namespace clump2d {

// What a kernel's contact gives (per unit thickness).
struct ContactForce {
  Vec2 force{};              // on b (on the element, against a wall), N/m
  double normal_force = 0.0;  // recorded on the pair (ElementPair::normal_force), N/m
  double shear_force = 0.0;   // recorded on the pair along t, N/m
  double dashpot_fn = 0.0;    // the normal force a fused dashpot may not make attractive, N/m
  double elastic = 0.0;       // stored in the springs now, J/m
  double dissipated = 0.0;    // slip (or a broken bond) this step, J/m
  double damped = 0.0;        // the kernel's own damping this step, J/m
  double couple = 0.0;        // a couple on b (on the element against a wall), N m/m; a receives -couple
  bool broken = false;        // a bond broke: the contact ends (the kernel zeroed its history)
};

// The kernel's type-level part and its per-step constants:
//   kType, kTouchAtContact, kFusesDashpot; param_specs(), history_slots(); a constructor from the
//   parsed parameters; kn(), ks() (N/m^2: the timestep's and the servo's stiffness); Step and
//   prepare(scene, friction_override) (this step's constants); slip_limit(step, fn, wall);
//   dispatch(f), which calls f with the tag type of this step's pass variant.
template <class K>
concept ContactKernelBase = requires(const K& k, const Scene& scene,
                                     const typename K::Step& step) {
  { K::kType } -> std::convertible_to<const char*>;
  { K::kTouchAtContact } -> std::convertible_to<bool>;
  { K::kFusesDashpot } -> std::convertible_to<bool>;
  { K::param_specs() } -> std::same_as<std::vector<ParamSpec>>;
  { K::history_slots() } -> std::same_as<std::vector<HistorySlot>>;
  requires std::constructible_from<K, const ParamValues&>;
  requires std::copy_constructible<K>;  // the pass runs on a copy on the stack
  { k.kn() } -> std::convertible_to<double>;
  { k.ks() } -> std::convertible_to<double>;
  { k.prepare(scene, 0.0) } -> std::same_as<typename K::Step>;
  { k.slip_limit(step, 0.0, false) } -> std::convertible_to<double>;
  k.dispatch([](auto) {});
};

// One pass variant V (a tag type dispatch passes): the contact tests, the end of a contact, and
// the forces of an element pair and of an element-wall contact (h: the contact's history row).
template <class K, class V>
concept ContactKernelVariant =
    requires(const K& k, V v, const typename K::Step& step, const Scene& scene, const PairFrame& pf, const PairKey& key,
             const WallFrame& wf, const WallPair& wp, double* h) {
      { K::in_contact(v, 0.0, 0.0, false) } -> std::convertible_to<bool>;
      { K::wall_in_contact(v, 0.0, 0.0, false) } -> std::convertible_to<bool>;
      { k.end(v, h) } -> std::convertible_to<double>;
      { k.pair(v, step, scene, pf, key, h) } -> std::same_as<ContactForce>;
      { k.wall(v, step, scene, wf, wp, h) } -> std::same_as<ContactForce>;
    };

// Every kernel has the plain variant std::false_type (a cohesive law adds std::true_type, checked
// where dispatch passes it: ContactLaw::step).
template <class K>
concept ContactKernel = ContactKernelBase<K> && ContactKernelVariant<K, std::false_type>;

}  // namespace clump2d
