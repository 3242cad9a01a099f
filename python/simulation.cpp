#include "simulation.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/cell_collapse_error.hpp"
#include "core/engine.hpp"
#include "protocols/observables.hpp"
#include "protocols/protocol.hpp"
#include "core/output_target.hpp"
#include "core/state_io.hpp"
#include "module_arrays.hpp"
#include "run/energy_ledger_check.hpp"
#include "run/run_guards.hpp"
#include "run/runner.hpp"
#include "scene_dict.hpp"
#include "scene_lock.hpp"
#include "step_count.hpp"

namespace clump2d::py_module {

namespace py = pybind11;

namespace {

using Columns = std::map<std::string, std::vector<double>>;

// The series columns of the state now (series.csv's), and user_work, the ledger's term for the
// velocities written from Python (zero in a CLI run, so series.csv has no such column).
void add_row(Columns& col, const Scene& s, const Observation& o) {
  const EnergyLedger& e = s.energy;
  const std::pair<const char*, double> values[] = {
      {"step", static_cast<double>(s.step)},
      {"time", s.time},
      {"eps_xx", o.eps_xx},
      {"eps_yy", o.eps_yy},
      {"eps_a", o.eps_a},
      {"eps_v", o.eps_v},
      {"sxx", o.sxx},
      {"syy", o.syy},
      {"sxy", o.sxy},
      {"p", o.p},
      {"q", o.q},
      {"sin_phi", o.sin_phi},
      {"sxx_wall", o.sxx_wall},
      {"syy_wall", o.syy_wall},
      {"coordination", o.coordination},
      {"unbalanced", o.unbalanced},
      {"kinetic", o.kinetic},
      {"solid_fraction", o.solid_fraction},
      {"elastic", s.elastic_energy},
      {"boundary_work", e.boundary_work},
      {"gravity_work", e.gravity_work},
      {"user_work", e.user_work},
      {"friction_dissipation", e.friction_dissipation},
      {"viscous_dissipation", e.viscous_dissipation},
      {"local_damping_dissipation", e.local_damping_dissipation},
      {"dashpot_dissipation", e.dashpot_dissipation},
      {"energy_error", energy_error(s, o.kinetic)},
      {"dt", s.dt},
      {"max_overlap_ratio", s.max_overlap_ratio},
  };
  for (const auto& [k, v] : values) col[k].push_back(v);
}

}  // namespace

Simulation::Simulation(LoadedScene loaded, const std::string& state, bool state_with_engines)
    : loaded_(std::move(loaded)), resumed_(!state.empty() && state_with_engines) {
  if (!state.empty()) load_state_file(loaded_.scene, state, state_with_engines);
  // A resumed ledger runs on from the file's: a velocity written before the first step is work.
  // The file may have been saved after a position edit whose energy only the next step computes
  // (the file has no field for a pending edit): the first step closes the ledger (step_after_edit).
  if (resumed_) {
    remember_kinetic();
    edited_ = true;
  }
}

void Simulation::remember_kinetic() { kinetic_left_ = loaded_.scene.kinetic_energy(); }

void Simulation::book_user_work() {
  // Before setup (a fresh ledger) the initial energy takes the state as it is; after a failure the
  // state is not a result and its ledger is left as the failure left it.
  if ((!set_up_ && !resumed_) || !failure_.empty()) return;
  Scene& s = loaded_.scene;
  const double now = s.kinetic_energy();
  // A NaN or inf written into a view is refused by the next step (refuse_non_finite_views), not
  // booked: the ledger keeps its last finite value.
  if (now == kinetic_left_ || !std::isfinite(now)) return;
  const double work = now - kinetic_left_;
  s.energy.user_work += work;
  // The ledger's kinetic term (the integrator's centred value) moves by the same amount until the
  // next step computes it again, so the balance between steps holds as well.
  s.kinetic_centred += work;
  kinetic_left_ = now;
}

void Simulation::refuse_if_failed(const char* what) const {
  if (!failure_.empty())
    throw NumericalError(std::string("Simulation.") + what + ": this Simulation failed earlier (" + failure_ +
                         "); its state is not a result, so it is not stepped or saved. Build a new Simulation");
}

void Simulation::refuse_non_finite_views() const {
  // The writeable views take any double: a NaN or inf velocity would make the step's state
  // non-finite and fail the Simulation. Refused before the step instead, with nothing stepped,
  // so that the caller can write a finite value and go on.
  if (std::isfinite(loaded_.scene.kinetic_energy())) return;
  const GrainArrays& g = loaded_.scene.grains;
  for (std::size_t i = 0; i < g.size(); ++i)
    for (const auto& [name, v] : {std::pair{"vx", g.vx[i]}, std::pair{"vy", g.vy[i]}, std::pair{"omega", g.omega[i]}})
      if (!std::isfinite(v))
        throw py::value_error("Simulation.step: grain " + std::to_string(i) + "'s " + name + " is " + std::to_string(v) +
                              " (written into a view): nothing stepped; write a finite value");
}

void Simulation::refuse_non_finite_state(const char* what) const {
  // A NaN or inf written into the views is no state: the file's loader refuses it, so a file that
  // could not be read back is not written either.
  const GrainArrays& g = loaded_.scene.grains;
  const std::pair<const char*, const std::vector<double>*> fields[] = {
      {"x", &g.x}, {"y", &g.y}, {"theta", &g.theta}, {"vx", &g.vx}, {"vy", &g.vy}, {"omega", &g.omega}};
  for (const auto& [name, v] : fields)
    for (std::size_t i = 0; i < v->size(); ++i)
      if (!std::isfinite((*v)[i]))
        throw NumericalError(std::string("Simulation.") + what + ": grain " + std::to_string(i) + "'s " + name + " is " +
                             std::to_string((*v)[i]) + ": a state with a non-finite value is not written");
}

namespace {

// The energy put in less the energy stored and dissipated (J/m): energy_error's numerator.
double ledger_gap(const Scene& s) {
  const EnergyLedger& e = s.energy;
  const double kinetic = s.step > 0 ? s.kinetic_centred : s.kinetic_energy();
  return e.initial + e.boundary_work + e.gravity_work + e.user_work -
         (s.elastic_energy + kinetic + e.friction_dissipation + e.viscous_dissipation + e.local_damping_dissipation +
          e.dashpot_dissipation);
}

}  // namespace

std::string step_after_edit(Scene& s) {
  // An edit of positions (a grain placed, a wall moved), of the grain list or of a stiffness
  // changes the energy stored in the springs, which only the next step's law pass computes. The
  // gap of the ledger over that one step is the edit's work (plus one step's integration error,
  // at the integrator's accuracy): booked as user work before the guards look, so a legitimate
  // edit is not a blow-up. A blow-up grows over many steps, each checked as before.
  const double before = ledger_gap(s);
  try {
    step_once(s);
  } catch (const CellCollapseError& e) {
    return "numerical failure at step " + std::to_string(s.step + 1) + ": " + e.what() +
           " (the cell was compressed below the collider's limit: a crushed packing)";
  }
  const double after = ledger_gap(s);
  if (std::isfinite(after)) s.energy.user_work += before - after;
  if (std::string why = StepGuard(s).check(s); !why.empty()) return "numerical blow-up at step " + std::to_string(s.step) + ": " + why;
  return "";
}

void Simulation::setup() {
  const SceneLock hold(lock_);
  if (set_up_) return;
  book_user_work();
  // A checkpoint's ledger continues (as `clump2d run --resume`); otherwise it starts here.
  setup_engines(loaded_.scene, !resumed_);
  set_up_ = true;
  remember_kinetic();
}

namespace {
// Steps between two looks at Python's signals (a few ms for small scenes; the GIL round trip costs
// microseconds).
constexpr long long kSignalCheckSteps = 1000;
}  // namespace

template <class OnRow>
void Simulation::advance_to(long long end, long long interval, OnRow&& on_row) {
  if (stepping_) throw std::runtime_error("Simulation: step() or run() called from inside a callback");
  setup();
  stepping_ = true;
  struct Done {
    bool& flag;
    ~Done() { flag = false; }
  } done{stepping_};
  Scene& s = loaded_.scene;
  while (s.step < end && !s.stop_requested) {
    // The next step something happens at: a row, a callback, the end.
    long long next = end;
    if (interval > 0) next = next_multiple(s.step, interval, next);
    for (const Callback& c : callbacks_) next = next_multiple(s.step, c.every, next);
    // Ctrl-C reaches Python only while it holds the GIL: chunks of at most kSignalCheckSteps steps
    // let a KeyboardInterrupt stop a long step(n) between two steps (the state stays a valid one).
    next = std::min(next, s.step + kSignalCheckSteps);
    refuse_non_finite_views();
    book_user_work();  // what a callback or the caller wrote into the views since the last chunk
    std::string failure;
    try {
      py::gil_scoped_release release;  // C++ only until the chunk is done; the lock stays held
      // After an edit of positions, grains or parameters, the first step closes the ledger
      // (step_after_edit); the rest of the chunk runs with the guards as always.
      if (edited_) {
        edited_ = false;
        failure = step_after_edit(s);
      }
      if (failure.empty() && s.step < next) failure = advance_checked(s, next - s.step);
    } catch (const std::exception& e) {
      // An error inside a step leaves it half done: not a state to go on from.
      failure_ = "an error inside step " + std::to_string(s.step + 1) + ": " + e.what();
      throw;
    }
    // As `clump2d run` exits 3: nothing after a failure comes back as if it were a result.
    if (!failure.empty()) {
      failure_ = failure;
      throw NumericalError(failure);
    }
    remember_kinetic();
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (interval > 0 && (s.step % interval == 0 || s.step == end || s.stop_requested)) on_row();
    const std::vector<Callback> due = callbacks_;  // a callback may add or remove callbacks
    py::object self = py::cast(this, py::return_value_policy::reference);
    for (const Callback& c : due)
      if (s.step % c.every == 0) c.fn(self);
  }
}

void Simulation::step(py::handle n) {
  const long long count = step_count(n, "Simulation.step: n");
  const SceneLock hold(lock_);
  refuse_if_failed("step");
  advance_to(step_end(loaded_.scene.step, count, "Simulation.step: n"), 0, [] {});
}

int Simulation::add_callback(py::function fn, py::handle every) {
  const long long period = step_count(every, "Simulation.add_callback: every");
  if (period < 1) throw py::value_error("Simulation.add_callback: every must be >= 1 step");
  const SceneLock hold(lock_);
  callbacks_.push_back({next_id_, std::move(fn), period});
  return next_id_++;
}

void Simulation::remove_callback(int id) {
  const SceneLock hold(lock_);
  const auto it = std::find_if(callbacks_.begin(), callbacks_.end(), [id](const Callback& c) { return c.id == id; });
  if (it == callbacks_.end()) throw py::key_error("Simulation.remove_callback: no callback " + std::to_string(id));
  callbacks_.erase(it);
}

py::dict Simulation::run(py::handle steps_arg, py::handle interval_arg, bool trajectory) {
  long long steps = step_count(steps_arg, "Simulation.run: steps");
  long long interval = step_count(interval_arg, "Simulation.run: interval");
  if (steps < -1) throw py::value_error("Simulation.run: steps = " + std::to_string(steps) + ": give a count >= 0, or -1 for the scene's step limit");
  if (interval < 0) throw py::value_error("Simulation.run: interval = " + std::to_string(interval) + ": give a count >= 1, or 0 for the scene's output_interval");
  const SceneLock hold(lock_);
  refuse_if_failed("run");
  setup();
  book_user_work();
  Scene& s = loaded_.scene;
  if (steps == -1) steps = std::max<long long>(0, s.max_steps - s.step);
  const long long end = step_end(s.step, steps, "Simulation.run: steps");
  if (interval == 0) interval = loaded_.settings.output_interval;
  Columns col;
  std::vector<std::string> stage;
  std::vector<std::vector<double>> tx, ty, tth, tvx, tvy, tom;
  auto record = [&]() {
    add_row(col, s, clump2d::observe(s, scratch_));
    stage.emplace_back(current_stage(s).name);
    if (trajectory) {
      tx.push_back(s.grains.x);
      ty.push_back(s.grains.y);
      tth.push_back(s.grains.theta);
      tvx.push_back(s.grains.vx);
      tvy.push_back(s.grains.vy);
      tom.push_back(s.grains.omega);
    }
  };
  // The first row is the initial state, with zero forces, as run_scene's (forces are defined by
  // a step); the observation of a step uses that step's forces: rows come after their step.
  if (s.step == 0) record();
  advance_to(end, interval, record);
  py::dict out;
  for (auto& [k, v] : col) out[py::str(k)] = to_array(v);
  out["stage"] = stage;
  if (trajectory) {
    const auto rows = static_cast<py::ssize_t>(tx.size());
    const auto n = static_cast<py::ssize_t>(s.grains.size());
    auto pack = [&](const std::vector<std::vector<double>>& t) {
      py::array_t<double> a({rows, n});
      double* d = a.mutable_data();
      for (py::ssize_t i = 0; i < rows; ++i) std::copy(t[static_cast<std::size_t>(i)].begin(), t[static_cast<std::size_t>(i)].end(), d + i * n);
      return a;
    };
    py::dict tr;
    tr["x"] = pack(tx);
    tr["y"] = pack(ty);
    tr["theta"] = pack(tth);
    tr["vx"] = pack(tvx);
    tr["vy"] = pack(tvy);
    tr["omega"] = pack(tom);
    out["trajectory"] = tr;
  }
  out["stop_reason"] = s.stop_reason;
  out["engine_summaries"] = engine_summaries(s);
  return out;
}

py::dict Simulation::observe() {
  const SceneLock hold(lock_);
  setup();
  book_user_work();
  const Scene& s = loaded_.scene;
  Columns col;
  add_row(col, s, clump2d::observe(s, scratch_));
  py::dict d;
  for (const auto& [k, v] : col) d[py::str(k)] = v.front();
  d["stage"] = std::string(current_stage(s).name);
  return d;
}

py::dict Simulation::summary() {
  const SceneLock hold(lock_);
  book_user_work();
  const Scene& s = loaded_.scene;
  py::dict d;
  d["scene"] = loaded_.settings.name;
  d["case_sha256"] = s.scene_hash;
  d["steps"] = s.step;
  d["time_s"] = s.time;
  d["dt_s"] = s.dt;
  d["grains"] = s.grains.size();
  d["elements"] = s.elements.size();
  d["stage"] = std::string(current_stage(s).name);
  d["stopped"] = s.stop_requested;
  // As summary.json of a run that exited 3: the failure is the stop reason and makes it invalid.
  d["stop_reason"] = failure_.empty() ? s.stop_reason : std::string("numerical failure");
  py::list invalid;
  if (!failure_.empty()) invalid.append(failure_);
  for (const Protocol* protocol : protocols_of(s))
    for (const std::string& r : protocol->invalid_reasons()) invalid.append(r);
  // The ledger's verdict, as summary.json's (run/energy_ledger_check.hpp): a dissipation beyond
  // what was put in (user work included) is no result, in Python either.
  for (const std::string& r : energy_ledger_reasons(s)) invalid.append(r);
  d["valid"] = invalid.empty();
  d["invalid_reasons"] = invalid;
  d["failure"] = failure_;
  const EnergyLedger& e = s.energy;
  py::dict energy;
  energy["boundary_work"] = e.boundary_work;
  energy["gravity_work"] = e.gravity_work;
  energy["user_work"] = e.user_work;
  energy["elastic"] = s.elastic_energy;
  energy["kinetic"] = s.kinetic_energy();
  energy["friction_dissipation"] = e.friction_dissipation;
  energy["viscous_dissipation"] = e.viscous_dissipation;
  energy["local_damping_dissipation"] = e.local_damping_dissipation;
  energy["dashpot_dissipation"] = e.dashpot_dissipation;
  energy["energy_error"] = energy_error(s, s.kinetic_energy());
  d["energy"] = energy;
  for (auto item : engine_summaries(s)) d[item.first] = item.second;
  return d;
}

py::dict Simulation::state() {
  const SceneLock hold(lock_);
  return scene_dict(loaded_);
}

void Simulation::save_state(const std::string& path) {
  const SceneLock hold(lock_);
  refuse_if_failed("save_state");
  check_output_target(path, "", "path");  // InputError: a device, pipe or link is never replaced
  refuse_non_finite_state("save_state");
  book_user_work();
  // The state file's ledger has no user-work term: it is saved inside the initial energy (the
  // energy the ledger started from), so a Simulation resumed from the file still balances.
  Scene& s = loaded_.scene;
  const EnergyLedger kept = s.energy;
  s.energy.initial += s.energy.user_work;
  s.energy.user_work = 0.0;
  try {
    save_state_file(s, path);
  } catch (...) {
    s.energy = kept;
    throw;
  }
  s.energy = kept;
}

long long Simulation::steps_done() {
  const SceneLock hold(lock_);
  return loaded_.scene.step;
}
double Simulation::time() {
  const SceneLock hold(lock_);
  return loaded_.scene.time;
}
bool Simulation::stopped() {
  const SceneLock hold(lock_);
  return loaded_.scene.stop_requested;
}
std::string Simulation::stop_reason() {
  const SceneLock hold(lock_);
  return loaded_.scene.stop_reason;
}
std::string Simulation::stage() {
  const SceneLock hold(lock_);
  return std::string(current_stage(loaded_.scene).name);
}
double Simulation::dt() {
  const SceneLock hold(lock_);
  return loaded_.scene.dt;
}

}  // namespace clump2d::py_module
