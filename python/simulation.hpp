// clump2d.Simulation: a native scene kept in memory, stepped from Python (YADE's O.run/O.step
// with PyRunner callbacks, LIGGGHTS' run N with fix python/invoke), looked at through numpy views
// of its grain and element arrays, and saved as a native state file.
//
// Threads: step() releases the GIL while the engines run, so another Python thread may call into
// the same Simulation meanwhile. Every method that touches the scene holds the Simulation's lock
// (SceneLock): a call from another thread waits until the stepping call returns, and sees the
// scene between two steps. The lock is recursive so that a callback (run by the stepping thread,
// which holds it) may look at the scene. Lock order: a thread never blocks on the lock while it
// holds the GIL (it releases the GIL first), so the stepping thread, which takes the GIL back
// while it holds the lock to run callbacks, cannot deadlock with a waiting one.
//
// Failures: a numerical blow-up (or any error inside a step) leaves a state that is not a result;
// the Simulation keeps the reason, summary() says invalid with it, and step(), run() and
// save_state() refuse it.
#pragma once

#include <pybind11/pybind11.h>

#include <mutex>
#include <string>
#include <vector>

#include "core/engine.hpp"
#include "run/scene_reader.hpp"

namespace clump2d::py_module {

// A numerical failure in a run (clump2d.NumericalError in Python, a RuntimeError): the runner's
// guards stopped it; nothing computed after the failure is returned.
struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Simulation {
 public:
  Simulation(LoadedScene loaded, const std::string& state, bool state_with_engines);
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  void setup();
  // Runs n steps (the runner's guards after every one; callbacks on their steps) or until a
  // protocol stops the run. Raises NumericalError on a blow-up, ValueError for a count that is
  // negative or would pass the 64-bit step counter.
  void step(pybind11::handle n);
  // Runs `steps` steps (-1: up to the scene's step limit), recording a row every `interval` steps
  // (0: output_interval) and at the first and last step: the series as numpy arrays, and per-row
  // grain trajectories when asked.
  pybind11::dict run(pybind11::handle steps, pybind11::handle interval, bool trajectory);

  // fn(simulation) after every step whose number is a multiple of `every` (as a PyRunner's
  // iterPeriod); returns an id for remove_callback.
  int add_callback(pybind11::function fn, pybind11::handle every);
  void remove_callback(int id);

  pybind11::dict grains(pybind11::handle self);    // views (velocities writeable)
  pybind11::dict elements(pybind11::handle self);  // views, read-only
  pybind11::dict contacts();                       // copies: the contact network now
  pybind11::dict walls();
  pybind11::dict observe();                        // the series row of the state now
  pybind11::dict summary();

  pybind11::dict state();
  void save_state(const std::string& path);
  long long steps_done();
  double time();
  bool stopped();
  std::string stop_reason();
  std::string stage();
  double dt();

 private:
  struct Callback {
    int id;
    pybind11::function fn;
    long long every;
  };
  // Steps to `end`, calling on_row after every step that is a multiple of `interval` (0: none).
  template <class OnRow>
  void advance_to(long long end, long long interval, OnRow&& on_row);
  // Raises NumericalError naming the earlier failure when this Simulation failed (what: the call).
  void refuse_if_failed(const char* what) const;
  void refuse_non_finite_state(const char* what) const;  // NumericalError naming the grain and field
  // Books velocities written since the engines last ran (through the views or in a callback) as
  // user work in the energy ledger: the change of kinetic energy they made.
  void book_user_work();
  void remember_kinetic();  // the kinetic energy the engines left, for book_user_work

  LoadedScene loaded_;
  bool set_up_ = false;
  bool resumed_ = false;   // loaded with the engines' state: the ledger continues the file's
  bool stepping_ = false;  // a callback may look at the scene, not step it
  std::string failure_;    // why the state is not a result ("" while it is one)
  double kinetic_left_ = 0.0;  // J/m, Scene::kinetic_energy() when the engines last ran
  int next_id_ = 0;
  std::vector<Callback> callbacks_;
  std::vector<long long> scratch_;
  std::recursive_mutex lock_;  // held by every call that touches the scene (SceneLock)
};

}  // namespace clump2d::py_module
