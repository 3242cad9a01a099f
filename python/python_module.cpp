// The Python module `clump2d` (pybind11, built for /usr/bin/python3.11 so that it imports inside
// `yade -n -x script.py`): the bridge between the native engine and YADE's Python scenes. It reads a
// scene file with the native reader (shapes, assemblies, exact disc-union mass, centroid and polar
// inertia), returns the data as numpy arrays, runs the native engine and returns its series, and
// reads/writes the native state files. YADE: none (YADE ships no C++ headers, so this module is
// the only way to share code with it); LIGGGHTS: none (run as a separate process).
//
// Units: SI per unit thickness (mass kg/m, inertia kg m, forces N/m), as in the Scene. A YADE slab
// of thickness t multiplies the extensive quantities by t; validation/yade/run_case.py does that.
#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/engine.hpp"
#include "core/input_error.hpp"
#include "core/observables.hpp"
#include "core/state_io.hpp"
#include "run/engine_registry.hpp"
#include "run/result_schema.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

namespace py = pybind11;
using namespace clump2d;

namespace {

template <class T>
py::array_t<T> to_array(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array_t<double> mat2(const Mat2& m) {
  py::array_t<double> a({2, 2});
  double* d = a.mutable_data();
  d[0] = m.xx;
  d[1] = m.xy;
  d[2] = m.yx;
  d[3] = m.yy;
  return a;
}

py::dict engine_params(const Engine& e) {
  py::dict d;
  const ParamValues& p = e.params();
  for (const auto& [k, v] : p.numbers) d[py::str(k)] = v;
  for (const auto& [k, v] : p.strings) d[py::str(k)] = v;
  for (const auto& [k, v] : p.vectors) d[py::str(k)] = py::make_tuple(v.x, v.y);
  py::list given;
  for (const auto& k : p.given_keys) given.append(k);
  d["_given"] = given;
  return d;
}

// Everything YADE needs to build the same scene (see read_scene's docstring).
py::dict scene_dict(const LoadedScene& ls) {
  const Scene& s = ls.scene;
  py::dict out;
  out["name"] = ls.settings.name;
  out["scene_file"] = s.scene_file;
  out["case_sha256"] = s.scene_hash;  // the key summary.json and `clump2d export` use
  out["seed"] = s.seed;
  out["thickness"] = s.thickness;
  out["density"] = s.density;
  out["dt"] = s.dt;
  out["time"] = s.time;
  out["step"] = s.step;
  out["steps"] = s.max_steps;
  out["output_interval"] = ls.settings.output_interval;
  out["stage"] = s.stage;

  const auto& el = s.elements;
  py::dict e;
  e["x"] = to_array(el.wx);
  e["y"] = to_array(el.wy);
  e["r"] = to_array(el.radius);
  e["grain"] = to_array(el.grain);
  e["ox"] = to_array(el.ox);
  e["oy"] = to_array(el.oy);
  out["elements"] = e;

  const auto& gr = s.grains;
  py::dict g;
  g["x"] = to_array(gr.x);
  g["y"] = to_array(gr.y);
  g["theta"] = to_array(gr.theta);
  g["vx"] = to_array(gr.vx);
  g["vy"] = to_array(gr.vy);
  g["omega"] = to_array(gr.omega);
  g["mass"] = to_array(gr.mass);
  g["inertia"] = to_array(gr.inertia);
  g["area"] = to_array(gr.area);
  g["blocked"] = to_array(gr.blocked);
  g["first_element"] = to_array(gr.first_element);
  g["element_count"] = to_array(gr.element_count);
  g["type"] = to_array(gr.type);
  out["grains"] = g;

  py::dict c;
  c["periodic"] = s.cell.periodic;
  c["h"] = mat2(s.cell.h);
  c["h_initial"] = mat2(s.cell.h_initial);
  c["velocity_gradient"] = mat2(s.cell.velocity_gradient);
  out["cell"] = c;

  // Element-pair contact histories (the collider's list), so another code can start from the same
  // tangential forces: "history" holds every listed law's values by their full names
  // ("<law>.<name>", Scene::history_layout); shear_x, shear_y, normal_x, normal_y repeat the slots of
  // those short names (yade_cundall_strack: the shear-force vector on b, N/m, and the normal of the
  // last evaluation), zero when no listed law keeps them.
  {
    const std::size_t n = s.pairs.size(), stride = s.history_layout.stride();
    const bool rows = s.pair_history.size() == n * stride;  // a hand-built list has none yet: zeros
    std::vector<int> a(n), b(n), ix(n), iy(n), touching(n);
    std::vector<double> fn(n), fs(n);
    for (std::size_t i = 0; i < n; ++i) {
      const ElementPair& p = s.pairs[i];
      a[i] = p.a;
      b[i] = p.b;
      ix[i] = p.image_x;
      iy[i] = p.image_y;
      touching[i] = static_cast<int>(p.touching);
      fn[i] = p.normal_force;
      fs[i] = p.shear_force;
    }
    py::dict pd, hist;
    pd["a"] = to_array(a);
    pd["b"] = to_array(b);
    pd["image_x"] = to_array(ix);
    pd["image_y"] = to_array(iy);
    pd["touching"] = to_array(touching);
    pd["normal_force"] = to_array(fn);
    pd["shear_force"] = to_array(fs);
    for (const char* short_name : {"shear_x", "shear_y", "normal_x", "normal_y"}) pd[short_name] = to_array(std::vector<double>(n, 0.0));
    for (std::size_t k = 0; k < stride; ++k) {
      std::vector<double> col(n);
      for (std::size_t i = 0; i < n; ++i) col[i] = rows ? s.pair_history[i * stride + k] : 0.0;
      const std::string& name = s.history_layout.slots[k].name;
      hist[py::str(name)] = to_array(col);
      const std::string short_name = name.substr(name.find('.') + 1);
      if (short_name == "shear_x" || short_name == "shear_y" || short_name == "normal_x" || short_name == "normal_y")
        pd[py::str(short_name)] = to_array(col);
    }
    pd["history"] = hist;
    out["pairs"] = pd;
  }

  py::list walls;
  for (const Wall& w : s.walls) {
    py::dict d;
    d["name"] = w.name;
    d["point"] = py::make_tuple(w.point.x, w.point.y);
    d["normal"] = py::make_tuple(w.normal.x, w.normal.y);
    d["velocity"] = py::make_tuple(w.velocity.x, w.velocity.y);
    walls.append(d);
  }
  out["walls"] = walls;

  py::list engines;
  for (const auto& eng : s.engines) {
    py::dict d;
    d["type"] = eng->type();
    d["params"] = engine_params(*eng);
    engines.append(d);
  }
  out["engines"] = engines;
  out["pipeline"] = ls.pipeline;
  out["grain_type_names"] = s.grain_type_names;
  return out;
}

// A numerical failure in a run (clump2d.NumericalError in Python, a RuntimeError).
struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A loaded scene kept alive across calls: step it, look at it, save it.
class Simulation {
 public:
  explicit Simulation(const std::string& path, const std::string& state, bool state_with_engines)
      : loaded_(read_scene_file(path)) {
    if (!state.empty()) load_state_file(loaded_.scene, state, state_with_engines);
  }

  void setup() {
    if (!set_up_) setup_engines(loaded_.scene);
    set_up_ = true;
  }

  // Runs `steps` steps (default: up to the scene's step limit), recording a row every
  // `interval` steps (default: the scene's output_interval) and at the first and last step.
  // Returns the series as numpy arrays, plus per-row grain trajectories when asked.
  py::dict run(long long steps, long long interval, bool trajectory) {
    setup();
    Scene& s = loaded_.scene;
    if (steps < 0) steps = s.max_steps - s.step;
    if (interval <= 0) interval = loaded_.settings.output_interval;
    std::map<std::string, std::vector<double>> col;
    std::vector<std::string> stage;
    std::vector<std::vector<double>> tx, ty, tth, tvx, tvy, tom;
    std::vector<long long> scratch;
    auto record = [&]() {
      const Observation o = observe(s, scratch);
      const EnergyLedger& e = s.energy;
      col["step"].push_back(static_cast<double>(s.step));
      col["time"].push_back(s.time);
      col["eps_xx"].push_back(o.eps_xx);
      col["eps_yy"].push_back(o.eps_yy);
      col["eps_a"].push_back(o.eps_a);
      col["eps_v"].push_back(o.eps_v);
      col["sxx"].push_back(o.sxx);
      col["syy"].push_back(o.syy);
      col["sxy"].push_back(o.sxy);
      col["p"].push_back(o.p);
      col["q"].push_back(o.q);
      col["sin_phi"].push_back(o.sin_phi);
      col["sxx_wall"].push_back(o.sxx_wall);
      col["syy_wall"].push_back(o.syy_wall);
      col["coordination"].push_back(o.coordination);
      col["unbalanced"].push_back(o.unbalanced);
      col["kinetic"].push_back(o.kinetic);
      col["solid_fraction"].push_back(o.solid_fraction);
      col["elastic"].push_back(s.elastic_energy);
      col["boundary_work"].push_back(e.boundary_work);
      col["gravity_work"].push_back(e.gravity_work);
      col["friction_dissipation"].push_back(e.friction_dissipation);
      col["viscous_dissipation"].push_back(e.viscous_dissipation);
      col["local_damping_dissipation"].push_back(e.local_damping_dissipation);
      col["dashpot_dissipation"].push_back(e.dashpot_dissipation);
      col["dt"].push_back(s.dt);
      col["max_overlap_ratio"].push_back(s.max_overlap_ratio);
      stage.push_back(s.stage);
      if (trajectory) {
        tx.push_back(s.grains.x);
        ty.push_back(s.grains.y);
        tth.push_back(s.grains.theta);
        tvx.push_back(s.grains.vx);
        tvy.push_back(s.grains.vy);
        tom.push_back(s.grains.omega);
      }
    };
    // The observation of a step uses that step's forces: record after the step that produced them.
    const long long end = s.step + steps;
    if (s.step == 0) {
      // Forces of the initial state, without moving anything, are not defined before a step: the
      // first row is the initial state with zero forces, as run_scene's.
      record();
    }
    std::string failure;
    {
      py::gil_scoped_release release;
      while (s.step < end && !s.stop_requested && failure.empty()) {
        const long long chunk = std::min(end, (s.step / interval + 1) * interval) - s.step;
        failure = advance_checked(s, chunk);  // the runner's guards, every step
        record();  // C++ containers only: no Python object is touched without the GIL
      }
    }
    // As `clump2d run` exits 3: no arrays of NaN come back as if they were a result.
    if (!failure.empty()) throw NumericalError(failure);
    py::dict out;
    for (auto& [k, v] : col) out[py::str(k)] = to_array(v);
    out["stage"] = stage;
    if (trajectory) {
      const py::ssize_t rows = static_cast<py::ssize_t>(tx.size());
      const py::ssize_t n = static_cast<py::ssize_t>(s.grains.size());
      auto pack = [&](const std::vector<std::vector<double>>& t) {
        py::array_t<double> a({rows, n});
        double* d = a.mutable_data();
        for (py::ssize_t i = 0; i < rows; ++i) std::copy(t[i].begin(), t[i].end(), d + i * n);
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
    std::string extra;
    for (const auto& eng : s.engines) {
      const std::string j = eng->summary_json();
      if (!j.empty()) extra += (extra.empty() ? "" : "\n") + j;
    }
    out["engine_summaries"] = extra;
    return out;
  }

  py::dict state() const { return scene_dict(loaded_); }
  void save_state(const std::string& path) const { save_state_file(loaded_.scene, path); }
  long long step() const { return loaded_.scene.step; }
  double time() const { return loaded_.scene.time; }

 private:
  LoadedScene loaded_;
  bool set_up_ = false;
};

}  // namespace

PYBIND11_MODULE(clump2d, m) {
  m.doc() = "clump2d native engine: scene reading, native runs and state files, for the YADE cross-check";
  m.attr("__version__") = CLUMP2D_VERSION;

  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<NumericalError>(m, "NumericalError", PyExc_RuntimeError);

  m.def(
      "read_scene",
      [](const std::string& path, const std::string& state, bool setup) {
        LoadedScene ls = read_scene_file(path);
        // As `clump2d run --from`: engines of the same type and parameters get their saved state
        // back, so setup=True gives the dt the native run from this state uses (a critical_timestep
        // engine keeps the dt it saved instead of recomputing it on the loaded contacts).
        if (!state.empty()) load_state_file(ls.scene, state, StateUse::continue_run);
        // setup=True runs the engines' setup (e.g. a critical_timestep engine fixes dt) without stepping.
        if (setup) setup_engines(ls.scene);
        return scene_dict(ls);
      },
      py::arg("path"), py::arg("state") = "", py::arg("setup") = false,
      R"doc(Reads a scene file (TOML) with the native reader, builds shapes and the assembly, and
returns a dict of numpy arrays (SI, per unit thickness):
  elements: x, y (world centre, m), r (m), grain (owning grain), ox, oy (body-frame offset, m)
  grains:   x, y (disc-union centroid, m), theta (rad), vx, vy (m/s), omega (rad/s), mass (kg/m),
            inertia (polar, kg m), area (m^2), blocked (bits x=1, y=2, rotation=4, driven boundary layer=8), first_element,
            element_count, type
  cell:     periodic, h (2x2 edge vectors as columns, m), h_initial, velocity_gradient (1/s)
  walls:    list of {name, point, normal, velocity}
  engines:  list of {type, params} in the listed order (params include defaults; _given lists
            the keys written in the file)
  dt, thickness, density, steps, output_interval, name, seed, case_sha256, pipeline
state: a native state file loaded into the scene first, as `clump2d run --from` loads it (the
mechanical state and the clock; engines with the same type and parameters restored).)doc");

  m.def(
      "run",
      [](const std::string& path, long long steps, long long interval, bool trajectory, const std::string& state) {
        Simulation sim(path, state, false);
        return sim.run(steps, interval, trajectory);
      },
      py::arg("path"), py::arg("steps") = -1, py::arg("interval") = 0, py::arg("trajectory") = false,
      py::arg("state") = "",
      R"doc(Runs the native engine on a scene file for `steps` steps (default: the scene's step limit) and
returns the series as numpy arrays with the columns of series.csv (stage as a list), one row
every `interval` steps (default: the scene's output_interval) plus the initial row.
trajectory=True adds trajectory = {x, y, theta, vx, vy, omega}, arrays (rows, grains).
state: start from a native state file (mechanical state only).)doc");

  m.def(
      "run_to_dir",
      [](const std::string& path, const std::string& out, const std::string& state) {
        LoadedScene ls = read_scene_file(path);
        RunOptions opt;
        opt.out_dir = out;
        opt.quiet = true;
        opt.progress = 0;
        if (!state.empty()) opt.from_state = std::filesystem::path(state);
        RunResult r;
        {
          py::gil_scoped_release release;
          r = run_scene(ls, opt);
        }
        return py::make_tuple(r.exit_code, r.message);
      },
      py::arg("path"), py::arg("out"), py::arg("state") = "",
      "Runs a scene exactly as `clump2d run` does, writing series.csv and summary.json into `out`; returns (exit_code, "
      "message).");

  m.def(
      "engines",
      []() {
        py::list l;
        for (const EngineInfo& row : engine_registry()) {
          py::dict d;
          d["name"] = row.name;
          d["category"] = row.category;
          d["doc"] = row.doc;
          d["counterpart"] = row.counterpart;
          l.append(d);
        }
        return l;
      },
      "The registry: every engine a scene may list.");

  // The result schema (run/result_schema.hpp): what a driver of another engine writes and computes.
  m.def("series_columns", &series_column_names, "The series.csv columns, in order.");
  m.def(
      "series_units", []() { return py::module_::import("json").attr("loads")(kSeriesUnits); },
      "series.columns.json as a dict: column -> unit and meaning.");
  m.def(
      "shear_metrics",
      [](const std::vector<std::string>& stage, const std::vector<double>& eps_a, const std::vector<double>& eps_v,
         const std::vector<double>& sin_phi) -> py::object {
        if (eps_a.size() != stage.size() || eps_v.size() != stage.size() || sin_phi.size() != stage.size())
          throw py::value_error("shear_metrics: stage, eps_a, eps_v and sin_phi must have one value per row");
        std::vector<SeriesRow> rows(stage.size());
        for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = {static_cast<long long>(i), eps_a[i], eps_v[i], sin_phi[i], stage[i]};
        const std::optional<ShearMetrics> sm = shear_metrics(rows);
        if (!sm) return py::none();
        // The keys as summary.json writes them (write_shear_metrics), not a second list of them;
        // the JSON text round-trips every double exactly.
        nlohmann::ordered_json j;
        write_shear_metrics(*sm, j);
        return py::module_::import("json").attr("loads")(j.dump());
      },
      py::arg("stage"), py::arg("eps_a"), py::arg("eps_v"), py::arg("sin_phi"),
      R"doc(The shear results of a series, as summary.json carries them (the same function the native
runner uses): sin_phi_max, phi_max_deg, eps_a_at_peak (the row of largest sin(phi)),
dilation_at_18 (eps_v at eps_a = 18 %, linear between rows; None when not reached),
phi_residual_deg (mean sin(phi) over the last 2 % of eps_a), eps_a_final, eps_v_final.
Rows of stage "shear" only are used; None when there is none.)doc");

  py::class_<Simulation>(m, "Simulation", "A native scene kept in memory: run it in pieces, look at it, save it.")
      .def(py::init<const std::string&, const std::string&, bool>(), py::arg("path"), py::arg("state") = "",
           py::arg("state_with_engines") = false)
      .def("setup", &Simulation::setup, "Sets the engines up (done by the first run call otherwise).")
      .def("run", &Simulation::run, py::arg("steps") = -1, py::arg("interval") = 0, py::arg("trajectory") = false,
           "Runs steps and returns the series rows recorded meanwhile (see clump2d.run).")
      .def("state", &Simulation::state, "The current scene as read_scene returns it.")
      .def("save_state", &Simulation::save_state, py::arg("path"), "Writes a native state file (full, with engines).")
      .def_property_readonly("step", &Simulation::step)
      .def_property_readonly("time", &Simulation::time);
}
