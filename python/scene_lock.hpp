// The lock every Simulation method takes before it touches the scene (simulation.hpp, Threads).
#pragma once

#include <pybind11/pybind11.h>

#include <mutex>

namespace clump2d::py_module {

// Takes `m` without ever blocking while this thread holds the GIL: when another thread holds the
// lock (it is stepping with the GIL released, or runs a callback), the GIL is released for the
// wait and taken back once the lock is ours. Must be constructed with the GIL held.
class SceneLock {
 public:
  explicit SceneLock(std::recursive_mutex& m) : lock_(m, std::try_to_lock) {
    if (!lock_.owns_lock()) {
      pybind11::gil_scoped_release release;
      lock_.lock();
    }
  }

 private:
  std::unique_lock<std::recursive_mutex> lock_;
};

}  // namespace clump2d::py_module
