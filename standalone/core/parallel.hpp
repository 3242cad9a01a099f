// Threads for the step's loops (OpenMP from gcc; compiled out without it).
//
// Results never depend on the thread count: every parallel loop either writes disjoint data
// (per grain, per pair) or leaves its sums to a serial pass in a fixed order (pair_loop.hpp) or
// to partial sums over fixed index blocks combined in block order (ordered_block_sum). So a run on
// 1, 2 or 16 threads is bit-identical, which tests/test_engine_threads.cpp checks.
//
// The count is a process setting, not simulation state: `clump2d run --threads N`, or the
// CLUMP2D_THREADS environment variable; default 1, because campaigns run one process per core
// and ctest runs tests side by side (oversubscribed OpenMP barriers spin and crawl).
#pragma once

#include <cstddef>
#include <vector>

namespace clump2d {

int step_threads();            // threads the step's loops use (>= 1)
void set_step_threads(int n);  // n >= 1; clamped to 1 without OpenMP
bool openmp_available();

// Loops over fewer items than this (elements for the per-grain and per-element loops, candidate
// pairs for the pair passes) run on one thread whatever step_threads() says. The threshold changes
// nothing in the results (every threaded loop gives the bits of the serial one), only the time.
// Default 65536: below it a second thread loses, because the other core must fetch every grain and
// element line the first one wrote in the step before (measured break-even near 4000 grains:
// docs/speed.md, "Measured with spatial grain order and the thread threshold").
// `CLUMP2D_MIN_PARALLEL_ITEMS` or set_min_parallel_items() change it: the determinism tests lower
// it so that their 400-grain scenes run the threaded paths.
std::size_t min_parallel_items();
void set_min_parallel_items(std::size_t n);

// Index blocks for ordered reductions: partial sums over [k B, (k+1) B) combined in k order give
// the same bits for any thread count (B is fixed, not derived from the thread count).
inline constexpr std::size_t kReductionBlock = 256;

}  // namespace clump2d
