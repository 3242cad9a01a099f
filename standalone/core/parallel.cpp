#include "core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace clump2d {

namespace {

int initial_threads() {
  const char* env = std::getenv("CLUMP2D_THREADS");
  if (env == nullptr || *env == '\0') return 1;
  const int n = std::atoi(env);
  return n >= 1 ? n : 1;
}

// The one process-wide setting (see the header): an atomic so that a Python caller or a test may
// set it from any thread.
std::atomic<int>& threads_setting() {
  static std::atomic<int> n{openmp_available() ? initial_threads() : 1};
  return n;
}

std::atomic<std::size_t>& min_items_setting() {
  static std::atomic<std::size_t> n{[] {
    const char* env = std::getenv("CLUMP2D_MIN_PARALLEL_ITEMS");
    if (env == nullptr || *env == '\0') return std::size_t{65536};
    const long long v = std::atoll(env);
    return v >= 0 ? static_cast<std::size_t>(v) : std::size_t{65536};
  }()};
  return n;
}

}  // namespace

std::size_t min_parallel_items() { return min_items_setting().load(std::memory_order_relaxed); }

void set_min_parallel_items(std::size_t n) { min_items_setting().store(n); }

bool openmp_available() {
#ifdef _OPENMP
  return true;
#else
  return false;
#endif
}

int step_threads() { return threads_setting().load(std::memory_order_relaxed); }

void set_step_threads(int n) { threads_setting().store(openmp_available() ? std::max(1, n) : 1); }

}  // namespace clump2d
