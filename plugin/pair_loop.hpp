// The element-pair pass every contact law and the contact dashpot run once per step, threaded
// with results independent of the thread count.
//
// A law supplies a kernel that evaluates one pair: it reads the grains and elements (never
// written during the pass), updates only its own ElementPair (history) and describes what the
// pair gives the grains in a PairContribution. The contributions are then added to the grains'
// forces and torques, the contact virial and the energy sums in pair order, on one thread. On one
// thread the two halves run fused, pair by pair (no scratch traffic); on several the kernels run
// in parallel into per-thread buffers and the same additions follow in the same order: the same
// floating-point operations in the same order, hence the same bits for 1, 2 or N threads.
//
// Cost: the serial half is ~10 additions per touching pair, against ~60-100 flops, a square root
// and a division in the kernel, so a second thread still gains on the pass (docs/speed.md).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/contact_kinematics.hpp"
#include "core/math2.hpp"
#include "core/parallel.hpp"
#include "core/scene.hpp"

namespace clump2d {

// What one element pair gives the grains this step (per unit thickness).
struct PairContribution {
  Vec2 force{};             // on grain b, N/m (grain a receives -force)
  double torque_a = 0.0;    // arm_a x force, N m/m (grain a receives -torque_a)
  double torque_b = 0.0;    // arm_b x force, N m/m (grain b receives +torque_b)
  Vec2 branch{};            // centroid of b's image minus centroid of a, m (contact virial)
  Vec2 stiffness{};         // servo stiffness terms (kn nx^2 + ks ny^2) lx^2, (kn ny^2 + ks nx^2) ly^2, N/m
  Vec2 viscosity{};         // the same with the dashpot coefficients cn, ct (N s/m^2): (cn nx^2 + ct ny^2) lx^2, ..., N s/m
  double elastic = 0.0;     // energy stored in the pair's springs now, J/m
  double dissipated = 0.0;  // energy the pair dissipated this step by slip or a broken bond, J/m
  double damped = 0.0;      // energy the pair's dashpot dissipated this step, J/m
  // A couple on the grains besides the force's moments (rolling_resistance's moment): +couple on
  // grain b, -couple on a, N m/m; with the energy its spring holds and its slip dissipated, J/m.
  double couple = 0.0;
  double couple_elastic = 0.0, couple_dissipated = 0.0;
  int grain_a = 0, grain_b = 0;
  bool has_force = false;
};

// A contact's couple, added to the grains after the law's forces (add_couples): +couple on grain
// b, -couple on a (grain_a < 0: a wall contact, b the element's grain).
struct GrainCouple {
  int grain_a, grain_b;
  double couple;  // N m/m
};

// Sums of a pass, added to the scene by the law at the end.
struct PairTotals {
  double elastic = 0.0;
  double dissipated = 0.0;
  double damped = 0.0;
  double max_overlap = 0.0;  // largest overlap / smaller radius
  Vec2 stiffness{};
  Vec2 viscosity{};
  // Couples (a pass with Couples): their energy sums, and the couples of the touching pairs in pair
  // order, added to the grains by the law once its wall contacts are done (add_couples).
  double couple_elastic = 0.0, couple_dissipated = 0.0;
  std::vector<GrainCouple>* couples = nullptr;
};

// Adds the couples a pass kept, in their order (ContactLaw: the element pairs' in pair order, then
// the wall contacts').
inline void add_couples(Scene& s, const std::vector<GrainCouple>& couples) {
  auto& torque = s.grains.torque;
  for (const GrainCouple& c : couples) {
    torque[c.grain_b] += c.couple;
    if (c.grain_a >= 0) torque[c.grain_a] -= c.couple;
  }
}

// Records force f (N/m) on grain b at the frame's contact point (-f on a).
CLUMP2D_HOT_INLINE void set_pair_force(PairContribution& c, const PairFrame& fr, Vec2 f) {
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
CLUMP2D_HOT_INLINE Vec2 pair_axis_stiffness(const PairFrame& fr, double kn, double ks) {
  const double nx2 = fr.n.x * fr.n.x, ny2 = fr.n.y * fr.n.y;
  return {(kn * nx2 + ks * ny2) * fr.branch.x * fr.branch.x, (kn * ny2 + ks * nx2) * fr.branch.y * fr.branch.y};
}

// The select of the spring laws: a pair is active while its elements overlap (centre distance
// below r_a + r_b; `touch_at_contact` also at exactly r_a + r_b, YADE's test) or while it was touching
// at the last step (a contact to end, or a cohesive bond). Reads the key and element positions only.
template <bool touch_at_contact = false>
CLUMP2D_HOT_INLINE bool overlapping_or_touching(const Scene& s, const PairKey& k) {
  Vec2 image;
  const Vec2 sep = pair_separation(s, k, image);
  const double reach = s.elements.radius[k.a] + s.elements.radius[k.b];
  const double d2 = dot(sep, sep), r2 = reach * reach;
  return (touch_at_contact ? d2 <= r2 : d2 < r2) | (k.touching != 0);
}

// The serial half: adds one contribution (same operations as apply_pair_force). AxisSums: add the
// servo's stiffness and viscosity terms too (only when a protocol asked for them:
// Scene::axis_sums_requested; nothing to add otherwise). Couples: sum the couples' energies and
// keep the couple of a touching pair in t.couples (added after the law's wall contacts).
template <bool AxisSums = true, bool Couples = false>
CLUMP2D_HOT_INLINE void add_contribution(Scene& s, const PairContribution& c, PairTotals& t) {
  t.elastic += c.elastic;
  t.dissipated += c.dissipated;
  t.damped += c.damped;
  if constexpr (Couples) {
    t.couple_elastic += c.couple_elastic;
    t.couple_dissipated += c.couple_dissipated;
  }
  if (!c.has_force) return;
  if constexpr (Couples) t.couples->push_back({c.grain_a, c.grain_b, c.couple});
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
  if constexpr (AxisSums) {
    t.stiffness.x += c.stiffness.x;
    t.stiffness.y += c.stiffness.y;
    t.viscosity.x += c.viscosity.x;
    t.viscosity.y += c.viscosity.y;
  }
}

// Kernels are lambdas called from two loops (serial and threaded): GCC then keeps them out of
// line, a call and a PairContribution through memory per candidate pair, which doubled the
// instructions of the pass (callgrind, 1000 grains). Laws mark them CLUMP2D_PAIR_KERNEL.
#if defined(__GNUC__)
#define CLUMP2D_PAIR_KERNEL __attribute__((always_inline))
#else
#define CLUMP2D_PAIR_KERNEL
#endif

// The pass's scratch, kept by each law between steps (capacity kept: no allocation per step once
// grown): per thread, the indices of the active pairs, the thread's part of the touching list and
// its contributions. One slot per thread, each on its own cache lines: with the three vectors'
// headers of both threads packed in one line, every push_back of one thread (it stores the end
// pointer) invalidated the other core's copy, and two threads ran the 1000-grain pass 2x slower
// than one (the vectors' contents were never shared: this was the headers alone).
struct alignas(64) PairThreadScratch {
  std::vector<std::uint32_t> active;
  std::vector<std::uint32_t> touching;  // threaded pass: this range's part of Scene::touching_pairs
  std::vector<PairContribution> contributions;
};
struct PairPassScratch {
  std::vector<PairThreadScratch> threads;  // C++17 aligned new: each slot 64-byte aligned
  PairThreadScratch& slot(std::size_t t) {
    if (threads.size() <= t) threads.resize(t + 1);
    return threads[t];
  }
};

// Runs kernel(PairKey&, ElementPair&, double* history, PairContribution&, double& max_overlap) over
// the pairs of scene.pairs that select(const PairKey&) calls active (history: the pair's row of
// Scene::pair_history; a law adds its history_offset), and adds the contributions in pair order:
// (a, b) order, merged from the list's two parts (scene.hpp), whatever the list's order.
// Couples: the contributions' couples are kept in totals.couples in that order, for the law to add
// after its wall contacts (add_couples).
//
// Two phases per block of pairs (kPairBlock). select sees the pair's 16-byte key (Scene::pair_keys: elements,
// image, touching flag) and the element positions; its verdicts are compacted into an index list
// without a branch (idx[m] = i; m += active), so the ~10 % of active candidates, scattered through
// the list, cost no mispredicted branch each (the dense 1000-grain state: ~2 x 1.4k per pass, tens of
// cycles each, a third of the dashpot's pass). The kernel then runs on the active pairs only, with
// the key and a reference to the 32-byte record (ElementPair, history), which it reads or writes: the pass
// streams the keys and touches the records of the active pairs alone. A kernel that changes
// `touching` writes it to both.
//
// On several threads each takes one span of the pair order (a contiguous range of each part, see
// run_pair_pass) and keeps only the contributions that add something (a force, or energy),
// in order, in its own buffer; the buffers are then added in thread order, which is pair order.
// Skipping the empty ones changes no bit: they would add +0.0 to the energy sums and nothing else.
// The first version kept one contribution per candidate pair in one shared array: the serial pass
// then streamed 1.5 MB written by the other core every step, and two threads ran 3x slower than one
// (1000 grains, 14.6k candidates, 1.5k touching).
// The pass runs in blocks of this many keys: select over a block, then the kernel on its active
// pairs, while the block's keys and the element lines the select read are still in L1/L2. Selecting
// the whole list first (15 MB of keys at 64k grains) evicted them before the kernel came back to
// the active ones (a third of the dashpot's time was those reloads).
inline constexpr std::size_t kPairBlock = 1024;

// The active records of the second part (contacts formed since the rebuild) are scattered through
// it, which the hardware prefetcher does not follow; at 64k grains the list is 58 MB and each such
// record a miss to memory. A block's records are prefetched once its active list is known, before
// the kernel runs on them (in the first part, the touching one, they are a stream anyway).
inline void prefetch_for_write(const void* p) {
#if defined(__GNUC__)
  __builtin_prefetch(p, 1);
#else
  (void)p;
#endif
}

// The threaded half shared by the passes: runs range(t, T, max_overlap, keep) on a team of
// `threads` threads (thread t of T takes its contiguous range and calls keep(c) per contribution in
// pair order), keeps in thread t's buffer the contributions that add something (a force, or energy),
// then adds the buffers in thread order, which is pair order. Returns the team size (0 without
// OpenMP, where the passes never call it).
template <bool AxisSums, bool Couples, class Range>
int run_team(Scene& s, PairPassScratch& scratch, PairTotals& totals, int threads, Range&& range) {
#ifdef _OPENMP
  scratch.slot(static_cast<std::size_t>(threads) - 1);  // all slots exist before the team starts
  double max_overlap = totals.max_overlap;
  int team = 1;
#pragma omp parallel num_threads(threads) reduction(max : max_overlap)
  {
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
#pragma omp single
    team = static_cast<int>(nt);
    std::vector<PairContribution>& mine = scratch.threads[t].contributions;
    mine.clear();
    range(t, nt, max_overlap, [&](const PairContribution& c) CLUMP2D_PAIR_KERNEL {
      if (c.has_force || c.elastic != 0.0 || c.dissipated != 0.0 || c.damped != 0.0 || c.couple_elastic != 0.0 ||
          c.couple_dissipated != 0.0)
        mine.push_back(c);
    });
  }
  totals.max_overlap = max_overlap;
  for (int t = 0; t < team; ++t)
    for (const PairContribution& c : scratch.threads[static_cast<std::size_t>(t)].contributions)
      add_contribution<AxisSums, Couples>(s, c, totals);
  return team;
#else
  (void)s, (void)scratch, (void)totals, (void)threads, (void)range;
  return 0;
#endif
}

// The pass runs over the list's two parts at once (scene.hpp: the collider puts the pairs touching
// at its rebuild first, then the others, each part in (a, b) order), merging them: the kernel sees
// the active pairs in (a, b) order, so the contributions add in the same order whenever the list
// was rebuilt, and the records of the touching pairs are read and written as one stream.
struct PairPartCursor {
  std::uint32_t* active;  // the active pairs of the part's current block (kPairBlock slots)
  std::size_t next, end;  // the part's candidates still to select: [next, end)
  std::size_t count = 0, taken = 0;
};

// The spans of the pair order the threads of run_pair_pass take. Thread t of T takes span t: the
// larger part cut in T equal ranges, the other cut where those ranges start (binary search). Each
// boundary is at least the one before it, so the spans cover both parts once even for a list
// whose parts are not sorted.
struct PairOrderSpans {
  const PairKey* keys;
  bool cut_head;                     // the first part (the touching one) is the one cut evenly
  std::size_t cut_lo, cut_hi;        // the part cut evenly
  std::size_t other_lo, other_hi;    // the other part
  PairOrderSpans(const PairKey* k, std::size_t split, std::size_t n)
      : keys(k),
        cut_head(split >= n - split),
        cut_lo(cut_head ? 0 : split),
        cut_hi(cut_head ? split : n),
        other_lo(cut_head ? split : 0),
        other_hi(cut_head ? n : split) {}
  std::uint64_t order_key(std::size_t i) const { return pair_order_key(keys[i].a, keys[i].b); }
  std::size_t lower_bound_key(std::size_t lo, std::size_t hi, std::uint64_t k) const {
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (order_key(mid) < k) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  }
  // Where span k of nt starts in the part cut evenly (cut) and in the other (other).
  void boundary(std::size_t k, std::size_t nt, std::size_t& cut, std::size_t& other) const {
    cut = cut_lo + (cut_hi - cut_lo) * k / nt;
    other = other_lo;
    for (std::size_t b = 1; b <= k; ++b) {
      const std::size_t c = cut_lo + (cut_hi - cut_lo) * b / nt;
      const std::size_t o = b == nt ? other_hi : (c < cut_hi ? lower_bound_key(other_lo, other_hi, order_key(c)) : other_hi);
      other = std::max(other, o);
    }
  }
};

template <bool AxisSums = true, bool Couples = false, class Select, class Kernel>
void run_pair_pass(Scene& s, PairPassScratch& scratch, PairTotals& totals, Select&& select, Kernel&& kernel) {
  s.ensure_pair_keys();
  ElementPair* const pairs = s.pairs.data();
  PairKey* const keys = s.pair_keys.data();
  double* const history = s.pair_history.data();
  const std::size_t stride = s.history_layout.stride();
  const std::size_t n = s.pairs.size(), split = s.pair_keys_split;
  const int threads = step_threads();
  const auto order_key = [keys](std::size_t i) { return pair_order_key(keys[i].a, keys[i].b); };
  // Selects the part's next block that has an active pair (or to its end) and prefetches the
  // records of its active pairs. The second part's select so runs ahead through its inactive
  // candidates as one stream; selecting the two parts in step through the pair order instead was
  // slower at 64k grains (docs/speed.md).
  const auto refill = [&](PairPartCursor& c) CLUMP2D_PAIR_KERNEL {
    c.count = c.taken = 0;
    while (c.count == 0 && c.next < c.end) {
      const std::size_t b1 = std::min(c.end, c.next + kPairBlock);
      for (std::size_t i = c.next; i < b1; ++i) {
        c.active[c.count] = static_cast<std::uint32_t>(i);
        c.count += select(static_cast<const PairKey&>(keys[i])) ? 1 : 0;
      }
      c.next = b1;
    }
    for (std::size_t j = 0; j < c.count; ++j) {
      prefetch_for_write(&pairs[c.active[j]]);
      if (stride) prefetch_for_write(history + c.active[j] * stride);
    }
  };
  // Runs emit(const PairContribution&) for the active pairs of [h0, h1) and [t0, t1) (the two
  // parts' ranges of one span of the pair order) in (a, b) order, and appends those touching after
  // the kernel to `touched`; `mine.active` is the thread's index scratch (grown once to two
  // blocks: no allocation per step).
  const auto for_active = [&](PairThreadScratch& mine, std::vector<std::uint32_t>& touched, std::size_t h0, std::size_t h1,
                              std::size_t t0, std::size_t t1, double& max_overlap, auto&& emit) CLUMP2D_PAIR_KERNEL {
    if (mine.active.size() < 2 * kPairBlock) mine.active.resize(2 * kPairBlock);
    PairPartCursor head{mine.active.data(), h0, h1}, tail{mine.active.data() + kPairBlock, t0, t1};
    for (;;) {
      if (head.taken == head.count && head.next < head.end) refill(head);
      if (tail.taken == tail.count && tail.next < tail.end) refill(tail);
      const bool from_head = head.taken < head.count, from_tail = tail.taken < tail.count;
      if (!from_head && !from_tail) break;
      const std::uint32_t i =
          from_head && (!from_tail || order_key(head.active[head.taken]) < order_key(tail.active[tail.taken]))
              ? head.active[head.taken++]
              : tail.active[tail.taken++];
      PairContribution c;
      kernel(keys[i], pairs[i], history + i * stride, c, max_overlap);
      emit(c);
      if (keys[i].touching) touched.push_back(i);
    }
  };
  s.touching_pairs.clear();
  if (threads <= 1 || n < min_parallel_items()) {
    for_active(scratch.slot(0), s.touching_pairs, 0, split, split, n, totals.max_overlap,
               [&](const PairContribution& c) CLUMP2D_PAIR_KERNEL { add_contribution<AxisSums, Couples>(s, c, totals); });
    return;
  }
  const PairOrderSpans spans(keys, split, n);
  const int team = run_team<AxisSums, Couples>(s, scratch, totals, threads, [&](std::size_t t, std::size_t nt, double& max_overlap, auto&& keep) {
    PairThreadScratch& mine = scratch.threads[t];
    mine.touching.clear();
    std::size_t c0, o0, c1, o1;
    spans.boundary(t, nt, c0, o0);
    spans.boundary(t + 1, nt, c1, o1);
    if (spans.cut_head) for_active(mine, mine.touching, c0, c1, o0, o1, max_overlap, keep);
    else for_active(mine, mine.touching, o0, o1, c0, c1, max_overlap, keep);
  });
  for (int t = 0; t < team; ++t) {
    const auto& part = scratch.threads[static_cast<std::size_t>(t)].touching;
    s.touching_pairs.insert(s.touching_pairs.end(), part.begin(), part.end());
  }
}

// Runs kernel(PairKey&, ElementPair&, double* history, PairContribution&, double& max_overlap) over
// the touching pairs alone (Scene::touching_pairs, ascending: pair order) and adds the contributions in that
// order, as run_pair_pass with select = touching would, without scanning the keys (the dashpot:
// 1.4k touching of 14.5k candidates at 1000 grains; 15 MB of keys at 64k). The kernel must not
// change `touching`. Threads take contiguous ranges of the list, as run_pair_pass.
template <bool AxisSums = true, class Kernel>
void run_touching_pass(Scene& s, PairPassScratch& scratch, PairTotals& totals, Kernel&& kernel) {
  s.ensure_pair_keys();
  ElementPair* const pairs = s.pairs.data();
  PairKey* const keys = s.pair_keys.data();
  double* const history = s.pair_history.data();
  const std::size_t stride = s.history_layout.stride();
  const std::uint32_t* const list = s.touching_pairs.data();
  const std::size_t n = s.touching_pairs.size();
  const int threads = step_threads();
  // The touching pairs are scattered through the keys and records: prefetch a few ahead.
  constexpr std::size_t ahead = 16;
  const auto for_range = [&](std::size_t lo, std::size_t hi, double& max_overlap, auto&& emit) CLUMP2D_PAIR_KERNEL {
    for (std::size_t j = lo; j < hi; ++j) {
      if (j + ahead < hi) {
        prefetch_for_write(&pairs[list[j + ahead]]);
        prefetch_for_write(&keys[list[j + ahead]]);
      }
      const std::uint32_t i = list[j];
      PairContribution c;
      kernel(keys[i], pairs[i], history + i * stride, c, max_overlap);
      emit(c);
    }
  };
  if (threads <= 1 || n < min_parallel_items()) {
    for_range(0, n, totals.max_overlap,
              [&](const PairContribution& c) CLUMP2D_PAIR_KERNEL { add_contribution<AxisSums>(s, c, totals); });
    return;
  }
  run_team<AxisSums, false>(s, scratch, totals, threads, [&](std::size_t t, std::size_t nt, double& max_overlap, auto&& keep) {
    for_range(n * t / nt, n * (t + 1) / nt, max_overlap, keep);
  });
}

}  // namespace clump2d
