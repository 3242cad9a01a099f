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

}  // namespace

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
