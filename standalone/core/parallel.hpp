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

// Loops shorter than this run serially: a parallel region costs a few microseconds, more than
// ~2000 contact evaluations on small scenes. The threshold changes nothing in the results.
inline constexpr std::size_t kMinParallelItems = 2048;

// Index blocks for ordered reductions: partial sums over [k B, (k+1) B) combined in k order give
// the same bits for any thread count (B is fixed, not derived from the thread count).
inline constexpr std::size_t kReductionBlock = 256;

}  // namespace clump2d
