// clump2d.Simulation: a native scene kept in memory, stepped from Python (YADE's O.run/O.step
// with PyRunner callbacks, LIGGGHTS' run N with fix python/invoke), looked at through numpy views
// of its grain and element arrays, and saved as a native state file.
#pragma once

#include <pybind11/pybind11.h>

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

  void setup();
  // Runs n steps (the runner's guards after every one; callbacks on their steps) or until a
  // protocol stops the run. Raises NumericalError on a blow-up.
  void step(long long n);
  // Runs `steps` steps (default: up to the scene's step limit), recording a row every `interval`
  // steps (default: output_interval) and at the first and last step: the series as numpy arrays,
  // and per-row grain trajectories when asked.
  pybind11::dict run(long long steps, long long interval, bool trajectory);

  // fn(simulation) after every step whose number is a multiple of `every` (as a PyRunner's
  // iterPeriod); returns an id for remove_callback.
  int add_callback(pybind11::function fn, long long every);
  void remove_callback(int id);

  pybind11::dict grains(pybind11::handle self);    // views (velocities writeable)
  pybind11::dict elements(pybind11::handle self);  // views, read-only
  pybind11::dict contacts() const;                 // copies: the contact network now
  pybind11::dict walls() const;
  pybind11::dict observe();                        // the series row of the state now
  pybind11::dict summary() const;

  pybind11::dict state() const;
  void save_state(const std::string& path) const;
  long long steps_done() const { return loaded_.scene.step; }
  double time() const { return loaded_.scene.time; }
  bool stopped() const { return loaded_.scene.stop_requested; }
  const std::string& stop_reason() const { return loaded_.scene.stop_reason; }
  std::string stage() const { return std::string(current_stage(loaded_.scene).name); }
  double dt() const { return loaded_.scene.dt; }

 private:
  struct Callback {
    int id;
    pybind11::function fn;
    long long every;
  };
  // Steps to `end`, calling on_row after every step that is a multiple of `interval` (0: none).
  template <class OnRow>
  void advance_to(long long end, long long interval, OnRow&& on_row);

  LoadedScene loaded_;
  bool set_up_ = false;
  bool stepping_ = false;  // a callback may look at the scene, not step it
  int next_id_ = 0;
  std::vector<Callback> callbacks_;
  std::vector<long long> scratch_;
};

}  // namespace clump2d::py_module
