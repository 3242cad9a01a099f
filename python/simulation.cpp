#include "simulation.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <map>

#include "core/engine.hpp"
#include "core/observables.hpp"
#include "core/output_target.hpp"
#include "core/state_io.hpp"
#include "module_arrays.hpp"
#include "run/contact_network.hpp"
#include "run/runner.hpp"
#include "scene_dict.hpp"

namespace clump2d::py_module {

namespace py = pybind11;

namespace {

using Columns = std::map<std::string, std::vector<double>>;

// The series columns (series.csv's, but energy_error) of the state now.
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
      {"friction_dissipation", e.friction_dissipation},
      {"viscous_dissipation", e.viscous_dissipation},
      {"local_damping_dissipation", e.local_damping_dissipation},
      {"dashpot_dissipation", e.dashpot_dissipation},
      {"dt", s.dt},
      {"max_overlap_ratio", s.max_overlap_ratio},
  };
  for (const auto& [k, v] : values) col[k].push_back(v);
}

}  // namespace

Simulation::Simulation(LoadedScene loaded, const std::string& state, bool state_with_engines)
    : loaded_(std::move(loaded)) {
  if (!state.empty()) load_state_file(loaded_.scene, state, state_with_engines);
}

void Simulation::setup() {
  if (!set_up_) setup_engines(loaded_.scene);
  set_up_ = true;
}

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
    if (interval > 0) next = std::min(next, (s.step / interval + 1) * interval);
    for (const Callback& c : callbacks_) next = std::min(next, (s.step / c.every + 1) * c.every);
    std::string failure;
    {
      py::gil_scoped_release release;  // C++ only until the chunk is done
      failure = advance_checked(s, next - s.step);
    }
    // As `clump2d run` exits 3: nothing after a failure comes back as if it were a result.
    if (!failure.empty()) throw NumericalError(failure);
    if (interval > 0 && (s.step % interval == 0 || s.step == end || s.stop_requested)) on_row();
    const std::vector<Callback> due = callbacks_;  // a callback may add or remove callbacks
    py::object self = py::cast(this, py::return_value_policy::reference);
    for (const Callback& c : due)
      if (s.step % c.every == 0) c.fn(self);
  }
}

void Simulation::step(long long n) {
  if (n < 0) throw py::value_error("Simulation.step: n must be >= 0");
  advance_to(loaded_.scene.step + n, 0, [] {});
}

int Simulation::add_callback(py::function fn, long long every) {
  if (every < 1) throw py::value_error("Simulation.add_callback: every must be >= 1 step");
  callbacks_.push_back({next_id_, std::move(fn), every});
  return next_id_++;
}

void Simulation::remove_callback(int id) {
  const auto it = std::find_if(callbacks_.begin(), callbacks_.end(), [id](const Callback& c) { return c.id == id; });
  if (it == callbacks_.end()) throw py::key_error("Simulation.remove_callback: no callback " + std::to_string(id));
  callbacks_.erase(it);
}

py::dict Simulation::run(long long steps, long long interval, bool trajectory) {
  setup();
  Scene& s = loaded_.scene;
  if (steps < 0) steps = s.max_steps - s.step;
  if (interval <= 0) interval = loaded_.settings.output_interval;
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
  advance_to(s.step + steps, interval, record);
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

py::dict Simulation::grains(py::handle self) {
  auto& g = loaded_.scene.grains;
  py::dict d;
  d["x"] = view(g.x, self, false);
  d["y"] = view(g.y, self, false);
  d["theta"] = view(g.theta, self, false);
  // Velocities may be set (as YADE's state.vel): the integrator reads them at the next step. In a
  // periodic cell they are the fluctuation part; the energy ledger does not see such a change.
  d["vx"] = view(g.vx, self, true);
  d["vy"] = view(g.vy, self, true);
  d["omega"] = view(g.omega, self, true);
  d["fx"] = view(g.fx, self, false);
  d["fy"] = view(g.fy, self, false);
  d["torque"] = view(g.torque, self, false);
  d["mass"] = view(g.mass, self, false);
  d["inertia"] = view(g.inertia, self, false);
  d["area"] = view(g.area, self, false);
  d["blocked"] = view(g.blocked, self, false);
  d["first_element"] = view(g.first_element, self, false);
  d["element_count"] = view(g.element_count, self, false);
  d["type"] = view(g.type, self, false);
  return d;
}

py::dict Simulation::elements(py::handle self) {
  auto& e = loaded_.scene.elements;
  py::dict d;
  d["x"] = view(e.wx, self, false);
  d["y"] = view(e.wy, self, false);
  d["r"] = view(e.radius, self, false);
  d["grain"] = view(e.grain, self, false);
  d["ox"] = view(e.ox, self, false);
  d["oy"] = view(e.oy, self, false);
  return d;
}

py::dict Simulation::contacts() const {
  const ContactNetwork c = contact_network(loaded_.scene);
  py::dict d;
  d["from"] = to_array(c.from);
  d["to"] = to_array(c.to);
  d["normal"] = to_array(c.normal);
  d["fn"] = to_array(c.fn);
  d["fs"] = to_array(c.fs);
  d["overlap"] = to_array(c.overlap);
  d["friction_limit"] = to_array(c.friction_limit);
  d["sliding"] = to_array(c.sliding);
  d["element_a"] = to_array(c.element_a);
  d["element_b"] = to_array(c.element_b);
  d["grain_a"] = to_array(c.grain_a);
  d["grain_b"] = to_array(c.grain_b);
  d["wall"] = to_array(c.wall);
  return d;
}

py::dict Simulation::walls() const {
  py::dict d;
  for (const Wall& w : loaded_.scene.walls) {
    py::dict one;
    one["point"] = py::make_tuple(w.point.x, w.point.y);
    one["normal"] = py::make_tuple(w.normal.x, w.normal.y);
    one["velocity"] = py::make_tuple(w.velocity.x, w.velocity.y);
    one["force"] = py::make_tuple(w.force.x, w.force.y);
    d[py::str(w.name)] = one;
  }
  return d;
}

py::dict Simulation::observe() {
  setup();
  const Scene& s = loaded_.scene;
  Columns col;
  add_row(col, s, clump2d::observe(s, scratch_));
  py::dict d;
  for (const auto& [k, v] : col) d[py::str(k)] = v.front();
  d["stage"] = std::string(current_stage(s).name);
  return d;
}

py::dict Simulation::summary() const {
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
  d["stop_reason"] = s.stop_reason;
  py::list invalid;
  for (const auto& e : s.engines)
    for (const std::string& r : e->invalid_reasons()) invalid.append(r);
  d["valid"] = invalid.empty();
  d["invalid_reasons"] = invalid;
  for (auto item : engine_summaries(s)) d[item.first] = item.second;
  return d;
}

py::dict Simulation::state() const { return scene_dict(loaded_); }
void Simulation::save_state(const std::string& path) const {
  check_output_target(path, "", "path");  // InputError: a device, pipe or link is never replaced
  save_state_file(loaded_.scene, path);
}

}  // namespace clump2d::py_module
