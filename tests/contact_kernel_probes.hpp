// Probe kernels for the ContactKernel concept (plugin/contact_kernel.hpp): one complete kernel and
// copies of it that each miss one requirement (tests/test_contact_kernel_concept.cpp,
// tests/compile_fail/contact_law_bad_kernel.cpp).
#pragma once

#include <type_traits>
#include <vector>

#include "plugin/contact_kernel.hpp"

namespace clump2d::probe {

// Everything but the members a probe varies: kType, the flags, the tables, the constructor, the
// stiffness, Step/prepare and the contact rules.
struct KernelParts {
  static constexpr const char* kType = "probe";
  static constexpr bool kTouchAtContact = false;
  static constexpr bool kFusesDashpot = false;
  static std::vector<ParamSpec> param_specs() { return {}; }
  static std::vector<HistorySlot> history_slots() { return {}; }
  explicit KernelParts(const ParamValues&) {}
  double kn() const { return 1.0; }
  double ks() const { return 1.0; }
  struct Step {
    double dt;
  };
  Step prepare(const Scene& s, double) const { return {s.dt}; }
  template <class F>
  void dispatch(F&& f) const {
    f(std::false_type{});
  }
  template <class V>
  static bool in_contact(V, double d2, double reach2, bool) {
    return d2 < reach2;
  }
  template <class V>
  static bool wall_in_contact(V, double distance, double radius, bool) {
    return distance < radius;
  }
  template <class V>
  double end(V, double*) const {
    return 0.0;
  }
};

struct Complete : KernelParts {
  using KernelParts::KernelParts;
  double slip_limit(const Step&, double fn, bool) const { return fn; }
  template <class V>
  ContactForce pair(V, const Step&, const Scene&, const PairFrame&, const PairKey&, double*) const {
    return {};
  }
  template <class V>
  ContactForce wall(V, const Step&, const Scene&, const WallFrame&, const WallPair&, double*) const {
    return {};
  }
};

// No slip_limit (the outputs' sliding flag reads it).
struct WithoutSlipLimit : KernelParts {
  using KernelParts::KernelParts;
  template <class V>
  ContactForce pair(V, const Step&, const Scene&, const PairFrame&, const PairKey&, double*) const {
    return {};
  }
  template <class V>
  ContactForce wall(V, const Step&, const Scene&, const WallFrame&, const WallPair&, double*) const {
    return {};
  }
};

// pair() returns a force vector, not a ContactForce.
struct PairReturnsVec2 : KernelParts {
  using KernelParts::KernelParts;
  double slip_limit(const Step&, double fn, bool) const { return fn; }
  template <class V>
  Vec2 pair(V, const Step&, const Scene&, const PairFrame&, const PairKey&, double*) const {
    return {};
  }
  template <class V>
  ContactForce wall(V, const Step&, const Scene&, const WallFrame&, const WallPair&, double*) const {
    return {};
  }
};

// No wall() (element-wall contacts).
struct WithoutWall : KernelParts {
  using KernelParts::KernelParts;
  double slip_limit(const Step&, double fn, bool) const { return fn; }
  template <class V>
  ContactForce pair(V, const Step&, const Scene&, const PairFrame&, const PairKey&, double*) const {
    return {};
  }
};

// A cohesive variant (std::true_type) that dispatch passes but pair() does not take.
struct CohesiveVariantUnhandled : Complete {
  using Complete::Complete;
  template <class F>
  void dispatch(F&& f) const {
    f(std::true_type{});
  }
  ContactForce pair(std::false_type, const Step&, const Scene&, const PairFrame&, const PairKey&, double*) const {
    return {};
  }
};

}  // namespace clump2d::probe
