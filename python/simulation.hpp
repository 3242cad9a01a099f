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

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/engine.hpp"
#include "run/scene_reader.hpp"
#include "run/vtk_frames.hpp"

namespace clump2d::py_module {

// A numerical failure in a run (clump2d.NumericalError in Python, a RuntimeError): the runner's
// guards stopped it; nothing computed after the failure is returned.
struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One step after an edit between steps, its energy booked as user work, then the runner's guards:
// "" or why the state is not sound (simulation.cpp).
std::string step_after_edit(Scene& s);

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

  // Control between steps (simulation_control.cpp, simulation_grains.cpp; docs/python.md,
  // Control): every call takes the lock and refuses a failed Simulation, every value is checked
  // (finite, within the reader's bounds) before anything changes.
  std::size_t wall_index(pybind11::handle key);  // an index or a name; IndexError / KeyError
  pybind11::dict wall_state(std::size_t i);
  // Moves wall i to `point` (m) or sets its velocity (m/s); None keeps the field.
  void set_wall(std::size_t i, pybind11::handle point, pybind11::handle velocity);
  // Sets grain i's position (m), angle (rad), velocity (m/s) and spin (rad/s); None keeps a field.
  // A position that overlaps another grain or a wall by more than max_overlap x the smaller
  // element radius is refused.
  void set_grain(std::size_t i, const pybind11::dict& fields, double max_overlap);
  pybind11::list engine_list();
  // Sets one parameter of engine `engine` (index or type) as the scene reader would read it.
  void set_param(pybind11::handle engine, const std::string& key, pybind11::handle value);
  // Appends a grain (world circles [[x, y, r], ...], or shape = an assembly type, placed at
  // x, y, angle); returns its index.
  int add_grain(pybind11::handle circles, pybind11::handle shape, const pybind11::dict& placement, double max_overlap);
  void remove_grain(std::size_t i);
  // Appends a frame of the four VTK datasets to the time series in `dir` (dir/vtk_*.pvd).
  void write_vtk(const std::string& dir);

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
  void refuse_non_finite_state(const char* what) const;
  void refuse_non_finite_views() const;  // ValueError naming the grain and field; nothing stepped  // NumericalError naming the grain and field
  // Books velocities written since the engines last ran (through the views or in a callback) as
  // user work in the energy ledger: the change of kinetic energy they made.
  void book_user_work();
  void remember_kinetic();  // the kinetic energy the engines left, for book_user_work

  // What edits share: the refusal of a failed or stepping Simulation, the engines set up again
  // after a change of the engine list's inputs, the overlap test of a placed grain.
  void refuse_edit(const char* what, bool structural);
  void mark_edited();  // positions, grains or parameters changed: the next step closes the ledger
  void resetup_engines();
  double worst_overlap(std::size_t g, std::string& with) const;
  // Keeps the memory of the numpy views handed out so far alive and frozen before the arrays
  // change size (simulation_grains.cpp, ViewGeneration): a view taken before an insertion or a
  // deletion never points at freed memory, and its writeable arrays become read-only.
  void retire_views();
  struct ViewGeneration;
  ViewGeneration* views_ = nullptr;  // the generation current views share (null: none handed out)
  pybind11::object view_owner(pybind11::handle self);  // the current generation's capsule
  void note_writeable(pybind11::handle array);
  void refuse_structural_edit(const char* what);  // also refuses a scene with a protocol

  LoadedScene loaded_;
  bool set_up_ = false;
  bool resumed_ = false;   // loaded with the engines' state: the ledger continues the file's
  bool stepping_ = false;  // a callback may look at the scene, not step it
  std::string failure_;    // why the state is not a result ("" while it is one)
  double kinetic_left_ = 0.0;  // J/m, Scene::kinetic_energy() when the engines last ran
  bool edited_ = false;        // a position, grain or parameter edit since the engines last ran
  std::map<std::string, std::unique_ptr<VtkSeries>> vtk_series_;  // write_vtk's series, by directory
  int next_id_ = 0;
  std::vector<Callback> callbacks_;
  std::vector<long long> scratch_;
  std::recursive_mutex lock_;  // held by every call that touches the scene (SceneLock)
};

}  // namespace clump2d::py_module
