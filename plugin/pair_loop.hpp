// The element-pair pass every contact law and the contact dashpot run once per step, threaded
// with results independent of the thread count.
//
// A law supplies a kernel that evaluates one pair: it reads the grains and elements (never
// written during the pass), updates only its own ElementPair (history) and describes what the
// pair gives the grains in a PairContribution. The contributions are then added to the grains'
// forces and torques, the contact virial and the energy sums in pair order, on one thread. On one
// thread the two halves run fused, pair by pair (no scratch traffic); on several the kernels run
// in parallel into a scratch array and the same additions follow in the same order: the same
// floating-point operations in the same order, hence the same bits for 1, 2 or N threads.
//
// Cost: the serial half is ~10 additions per touching pair, against ~60-100 flops, a square root
// and a division in the kernel, so two threads still gain ~1.6x on the pass (issue 8's figures).
#pragma once

#include <cstddef>
#include <vector>

#include "core/math2.hpp"
#include "core/parallel.hpp"
#include "core/scene.hpp"
#include "plugin/contact_kinematics.hpp"

namespace clump2d {

// What one element pair gives the grains this step (per unit thickness).
struct PairContribution {
  Vec2 force{};             // on grain b, N/m (grain a receives -force)
  double torque_a = 0.0;    // arm_a x force, N m/m (grain a receives -torque_a)
  double torque_b = 0.0;    // arm_b x force, N m/m (grain b receives +torque_b)
  Vec2 branch{};            // centroid of b's image minus centroid of a, m (contact virial)
  Vec2 stiffness{};         // servo stiffness terms (kn nx^2 + ks ny^2) lx^2, (kn ny^2 + ks nx^2) ly^2, N/m
  double elastic = 0.0;     // energy stored in the pair's springs now, J/m
  double dissipated = 0.0;  // energy the pair dissipated this step by slip or a broken bond, J/m
  double damped = 0.0;      // energy the pair's dashpot dissipated this step, J/m
  int grain_a = 0, grain_b = 0;
  bool has_force = false;
};

// Sums of a pass, added to the scene by the law at the end.
struct PairTotals {
  double elastic = 0.0;
  double dissipated = 0.0;
  double damped = 0.0;
  double max_overlap = 0.0;  // largest overlap / smaller radius
  Vec2 stiffness{};
};

// Records force f (N/m) on grain b at the frame's contact point (-f on a).
inline void set_pair_force(PairContribution& c, const PairFrame& fr, Vec2 f) {
  c.force = f;
  c.torque_a = cross(fr.arm_a, f);
  c.torque_b = cross(fr.arm_b, f);
  c.branch = fr.branch;
  c.grain_a = fr.grain_a;
  c.grain_b = fr.grain_b;
  c.has_force = true;
}

// The servo's stiffness estimate of a linear contact (kn, ks in N/m^2) along the cell axes: the
// stress increment per unit affine strain of each axis, summed over contacts (see
// biaxial_measure.hpp, servo_stiffness); branch l and normal n from the frame.
inline Vec2 pair_axis_stiffness(const PairFrame& fr, double kn, double ks) {
  const double nx2 = fr.n.x * fr.n.x, ny2 = fr.n.y * fr.n.y;
  return {(kn * nx2 + ks * ny2) * fr.branch.x * fr.branch.x, (kn * ny2 + ks * nx2) * fr.branch.y * fr.branch.y};
}

// The serial half: adds one contribution (same operations as apply_pair_force).
inline void add_contribution(Scene& s, const PairContribution& c, PairTotals& t) {
  t.elastic += c.elastic;
  t.dissipated += c.dissipated;
  t.damped += c.damped;
  if (!c.has_force) return;
  auto& gr = s.grains;
  gr.fx[c.grain_b] += c.force.x;
  gr.fy[c.grain_b] += c.force.y;
  gr.torque[c.grain_b] += c.torque_b;
  gr.fx[c.grain_a] -= c.force.x;
  gr.fy[c.grain_a] -= c.force.y;
  gr.torque[c.grain_a] -= c.torque_a;
  Mat2& v = s.contact_virial;
  v.xx += c.force.x * c.branch.x;
  v.xy += c.force.x * c.branch.y;
  v.yx += c.force.y * c.branch.x;
  v.yy += c.force.y * c.branch.y;
  t.stiffness.x += c.stiffness.x;
  t.stiffness.y += c.stiffness.y;
}

// Kernels are lambdas called from two loops (serial and threaded): GCC then keeps them out of
// line, a call and a PairContribution through memory per candidate pair, which doubled the
// instructions of the pass (callgrind, 1000 grains). Laws mark them CLUMP2D_PAIR_KERNEL.
#if defined(__GNUC__)
#define CLUMP2D_PAIR_KERNEL __attribute__((always_inline))
#else
#define CLUMP2D_PAIR_KERNEL
#endif

// Runs kernel(ElementPair&, PairContribution&, double& max_overlap) over scene.pairs and adds the
// contributions in pair order. `scratch` is the law's own buffer (kept between steps: no
// allocation per step once it has grown).
template <class Kernel>
void run_pair_pass(Scene& s, std::vector<PairContribution>& scratch, PairTotals& totals, Kernel&& kernel) {
  auto& pairs = s.pairs;
  const std::size_t n = pairs.size();
  const int threads = step_threads();
  if (threads <= 1 || n < kMinParallelItems) {
    for (std::size_t i = 0; i < n; ++i) {
      PairContribution c;
      kernel(pairs[i], c, totals.max_overlap);
      add_contribution(s, c, totals);
    }
    return;
  }
  if (scratch.size() < n) scratch.resize(n);
  double max_overlap = totals.max_overlap;
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : max_overlap)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    PairContribution& c = scratch[static_cast<std::size_t>(i)];
    c = PairContribution{};
    kernel(pairs[static_cast<std::size_t>(i)], c, max_overlap);
  }
  totals.max_overlap = max_overlap;
  for (std::size_t i = 0; i < n; ++i) add_contribution(s, scratch[i], totals);
}

}  // namespace clump2d
