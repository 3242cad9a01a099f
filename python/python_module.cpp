// The Python module `clump2d` (pybind11, built for /usr/bin/python3.11 so that it imports inside
// `yade -n -x script.py`): the native engine from Python (docs/python.md), and the bridge to
// YADE's Python scenes. It reads a scene (a file, a TOML string or a dict: scene_source.hpp) with
// the native reader (shapes, assemblies, exact disc-union mass, centroid and polar inertia),
// returns the data as numpy arrays, runs and steps the native engine (simulation.hpp), and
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
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/grain_fields.hpp"
#include "core/input_error.hpp"
#include "core/state_io.hpp"
#include "protocols/biaxial_protocol.hpp"
#include "run/engine_registry.hpp"
#include "run/result_schema.hpp"
#include "run/series_columns.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"
#include "image_binding.hpp"
#include "scene_dict.hpp"
#include "scene_source.hpp"
#include "control_bindings.hpp"
#include "simulation.hpp"

namespace py = pybind11;
using namespace clump2d;
using namespace clump2d::py_module;

namespace {

// clump2d.InputError (a ValueError) carries the C++ error's parts: .file, .key, .reason.
void register_input_error(py::module_& m) {
  static py::exception<InputError> type(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object error = py::reinterpret_borrow<py::object>(type.ptr())(e.what());
      error.attr("file") = e.file();
      error.attr("key") = e.key();
      error.attr("reason") = e.reason();
      PyErr_SetObject(type.ptr(), error.ptr());
    }
  });
}

constexpr const char* kSourceDoc = R"doc(source: a scene file's path (str or os.PathLike), a TOML string (a str with a newline or
an '='), or a dict with the scene file's structure, e.g. {"scene": {"steps": 1000}, "grain":
[{"elements": [[0, 0, 0.01]]}], "engine": [{"type": "leapfrog"}]}. Relative paths in a string or
dict scene resolve against base_dir (default: the working directory).)doc";

// read_scene, scene_toml, run: scenes in, results out.
void bind_scene_functions(py::module_& m) {
  m.def(
      "read_scene",
      [](py::object source, const std::string& state, bool setup, const std::string& base_dir) {
        LoadedScene ls = load_scene_source(source, base_dir);
        // As `clump2d run --from`: engines of the same type and parameters get their saved state
        // back, so setup=True gives the dt the native run from this state uses (a critical_timestep
        // engine keeps the dt it saved instead of recomputing it on the loaded contacts).
        if (!state.empty()) load_state_file(ls.scene, state, StateUse::continue_run);
        // setup=True runs the engines' setup (e.g. a critical_timestep engine fixes dt) without stepping.
        if (setup) setup_engines(ls.scene);
        return scene_dict(ls);
      },
      py::arg("source"), py::arg("state") = "", py::arg("setup") = false, py::arg("base_dir") = "",
      (std::string(R"doc(Reads a scene with the native reader, builds shapes and the assembly, and returns a dict of
numpy arrays (SI, per unit thickness):
  elements: x, y (world centre, m), r (m), grain (owning grain), ox, oy (body-frame offset, m)
  grains:   x, y (disc-union centroid, m), theta (rad), vx, vy (m/s), omega (rad/s), mass (kg/m),
            inertia (polar, kg m), area (m^2), blocked (blocked freedoms x=1, y=2, rotation=4; 8 = the collider exclusion of a driven boundary layer, no contacts between two grains carrying it), first_element,
            element_count, type
  cell:     periodic, h (2x2 edge vectors as columns, m), h_initial, velocity_gradient (1/s)
  walls:    list of {name, point, normal, velocity}
  engines:  list of {type, params} in the listed order (params include defaults; _given lists
            the keys written in the file)
  dt, thickness, density, steps, output_interval, name, seed, case_sha256, pipeline
state: a native state file loaded into the scene first, as `clump2d run --from` loads it (the
mechanical state and the clock; engines with the same type and parameters restored).
)doc") + kSourceDoc).c_str());

  m.def(
      "scene_toml", [](py::object scene) { return scene_toml(scene); }, py::arg("scene"),
      "The TOML text of a dict scene: what read_scene and Simulation parse (and hash as case_sha256); save it "
      "to run the same scene with `clump2d run`.");

  m.def(
      "run",
      [](py::object source, py::object steps, py::object interval, bool trajectory, const std::string& state,
         const std::string& base_dir) {
        Simulation sim(load_scene_source(source, base_dir), state, false);
        return sim.run(steps, interval, trajectory);
      },
      py::arg("source"), py::arg("steps") = -1, py::arg("interval") = 0, py::arg("trajectory") = false,
      py::arg("state") = "", py::arg("base_dir") = "",
      (std::string(R"doc(Runs the native engine on a scene for `steps` steps (default: the scene's step limit) and
returns the series as numpy arrays with the columns of series.csv (stage as a list), one row
every `interval` steps (default: the scene's output_interval) plus the initial row, the
stop_reason and engine_summaries (a dict, as summary.json carries them).
trajectory=True adds trajectory = {x, y, theta, vx, vy, omega}, arrays (rows, grains).
state: start from a native state file (mechanical state only). Raises NumericalError where
`clump2d run` exits 3.
)doc") + kSourceDoc).c_str());

}

// run_to_dir and engines: the CLI's run and registry.
void bind_cli_functions(py::module_& m) {
  m.def(
      "run_to_dir",
      [](py::object source, const std::string& out, const std::string& state, const std::string& base_dir) {
        LoadedScene ls = load_scene_source(source, base_dir);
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
      py::arg("source"), py::arg("out"), py::arg("state") = "", py::arg("base_dir") = "",
      "Runs a scene exactly as `clump2d run` does, writing series.csv, summary.json and the rest into `out`; "
      "returns (exit_code, message).");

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

}

// clump2d.Simulation (simulation.hpp), and its control calls (control_bindings.cpp).
void bind_simulation(py::module_& m) {
  py::class_<Simulation> simulation(m, "Simulation",
                         "A native scene kept in memory: step it with callbacks, look at it through numpy views, save it "
                         "(docs/python.md).");
  simulation.def(py::init([](py::object source, const std::string& state, bool state_with_engines, const std::string& base_dir) {
             return std::make_unique<Simulation>(load_scene_source(source, base_dir), state, state_with_engines);
           }),
           py::arg("source"), py::arg("state") = "", py::arg("state_with_engines") = false, py::arg("base_dir") = "",
           (std::string("state: a native state file loaded first (state_with_engines: with the engines' own state, as a "
                        "checkpoint).\n") + kSourceDoc).c_str())
      .def("setup", &Simulation::setup, "Sets the engines up (done by the first step or run otherwise).")
      .def("step", &Simulation::step, py::arg("n") = 1,
           "Runs n steps, or fewer when a protocol stops the run (see stopped), with the runner's numerical guards "
           "after every step and the callbacks on their steps. Raises NumericalError on a blow-up, and on every call "
           "after one (a failed Simulation is not stepped); ValueError for n < 0 or a count past the 64-bit step "
           "counter. Releases the GIL while the engines run; another thread's calls on this Simulation wait.")
      .def("run", &Simulation::run, py::arg("steps") = -1, py::arg("interval") = 0, py::arg("trajectory") = false,
           "Runs steps and returns the series rows recorded meanwhile (see clump2d.run; steps=-1: up to the scene's "
           "step limit). Refuses a failed Simulation and counts as step() does.")
      .def("add_callback", &Simulation::add_callback, py::arg("fn"), py::arg("every"),
           "Calls fn(simulation) after every step whose number is a multiple of `every` (YADE's PyRunner with "
           "iterPeriod), during step() and run(). Returns an id for remove_callback. An exception in fn stops the "
           "stepping at that step and propagates.")
      .def("remove_callback", &Simulation::remove_callback, py::arg("id"))
      .def_property_readonly(
          "grains", [](py::object self) { return self.cast<Simulation&>().grains(self); },
          "numpy views (no copy) of the per-grain arrays: x, y (m), theta (rad), vx, vy (m/s; the fluctuation part in "
          "a periodic cell), omega (rad/s), fx, fy (N/m), torque (N m/m): the last step's, mass (kg/m), inertia "
          "(kg m), area (m^2), blocked, first_element, element_count, type. vx, vy and omega are writeable (the "
          "energy ledger books a write as user_work before the next step); the others are read-only. Read or write "
          "them only while no other thread steps this Simulation (docs/python.md, Threads).")
      .def_property_readonly(
          "elements", [](py::object self) { return self.cast<Simulation&>().elements(self); },
          "numpy views (read-only) of the per-element arrays: x, y (world centre, m), r (m), grain, ox, oy (body "
          "frame, m).")
      .def("contacts", &Simulation::contacts,
           "The contact network now (copies; run/contact_network.hpp): from, to, normal ((n, 2) arrays, m and unit), "
           "fn, fs (N/m), overlap (m), friction_limit (N/m), sliding, element_a, element_b, grain_a, grain_b, wall "
           "(-1 for element pairs).")
      .def("observe", &Simulation::observe, "The series row of the state now, as a dict (series.csv's columns).")
      .def("summary", &Simulation::summary,
           "A dict: scene, case_sha256, steps, time_s, dt_s, grains, elements, stage, stopped, stop_reason, valid, "
           "invalid_reasons, failure (the numerical failure, \"\" when none), energy (the ledger, user_work "
           "included, and energy_error), and the engines' summaries (a protocol's stages) as summary.json carries "
           "them. After a failure valid is False with the failure as the first invalid reason.")
      .def("state", &Simulation::state, "The current scene as read_scene returns it (copies).")
      .def("save_state", &Simulation::save_state, py::arg("path"),
           "Writes a native state file (full, with engines). Refuses a failed Simulation (NumericalError).")
      .def_property_readonly("steps_done", &Simulation::steps_done, "The step count (the scene's clock).")
      .def_property_readonly("time", &Simulation::time, "Simulated time, s.")
      .def_property_readonly("dt", &Simulation::dt, "The timestep, s (after setup).")
      .def_property_readonly("stage", &Simulation::stage)
      .def_property_readonly("stopped", &Simulation::stopped, "A protocol ended the run (stop_reason says why).")
      .def_property_readonly("stop_reason", &Simulation::stop_reason);
  bind_control(m, simulation);
}

}  // namespace

PYBIND11_MODULE(clump2d, m) {
  m.doc() = "clump2d native engine: build, run and step scenes; read and write state files (docs/python.md)";
  m.attr("__version__") = CLUMP2D_VERSION;

  register_input_error(m);
  py::register_exception<NumericalError>(m, "NumericalError", PyExc_RuntimeError);
  // A failed write (disk full, permissions): where `clump2d run` exits 5.
  py::register_exception<OutputError>(m, "OutputError", PyExc_OSError);

  register_image_functions(m);  // shapes_from_image (image_binding.cpp)
  bind_scene_functions(m);
  bind_cli_functions(m);

  // The result schema (run/result_schema.hpp): what a driver of another engine writes and computes.
  m.def("series_columns", &series_column_names, "The series.csv columns, in order.");
  m.def(
      "series_units", []() { return py::module_::import("json").attr("loads")(series_units_json()); },
      "series.columns.json as a dict: column -> unit and meaning.");
  m.def(
      "grain_fields",
      []() {
        py::list out;
        for (const GrainField& f : grain_fields()) {
          py::dict d;
          d["name"] = f.name;
          d["unit"] = f.unit;
          d["state"] = (f.outputs & kGrainState) != 0;
          d["python_view"] = (f.outputs & kGrainPythonView) != 0;
          d["writeable"] = (f.outputs & kGrainPythonWrite) != 0;
          d["scene_dict"] = (f.outputs & kGrainSceneDict) != 0;
          d["export"] = (f.outputs & kGrainExport) != 0;
          d["vtk"] = f.vtk.name ? py::object(py::str(f.vtk.name)) : py::object(py::none());
          out.append(d);
        }
        return out;
      },
      "The per-grain fields (core/grain_fields.hpp), in order: name, unit and the outputs that carry each "
      "(state file, Simulation.grains view and whether it may be written, scene dict, `clump2d export`, the "
      "grains .vtp array's name or None).");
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
phi_residual_deg (mean sin(phi) over the last 2 % of eps_a), phi_max_smoothed_deg (the peak of the
mean sin(phi) over 0.5 % of eps_a), phi_peak_trend_deg (when the peak lies within 0.25 % of an end of
the shear rows: the line through the other rows of its window at its eps_a; None otherwise),
eps_a_final, eps_v_final. Rows of stage "shear" only are used;
None when there is none.)doc");

  m.def(
      "peak_spike_reason",
      [](const py::dict& metrics) {
        ShearMetrics sm;
        sm.phi_max_deg = metrics["phi_max_deg"].cast<double>();
        sm.eps_a_at_peak = metrics["eps_a_at_peak"].cast<double>();
        sm.phi_max_smoothed_deg = metrics["phi_max_smoothed_deg"].cast<double>();
        // Absent or None: the peak's window is whole (or the metrics predate the key).
        if (metrics.contains("phi_peak_trend_deg") && !metrics["phi_peak_trend_deg"].is_none())
          sm.phi_peak_trend_deg = metrics["phi_peak_trend_deg"].cast<double>();
        return peak_spike_reason(sm);
      },
      py::arg("metrics"),
      R"doc(Why the peak of shear_metrics(...) is not a result (phi_max more than the native runner's
tolerance above phi_max_smoothed_deg and, when not None, above phi_peak_trend_deg: one sample's
spike; a curve rising into its last row is not one), as the native summary.json's
invalid_reasons says it; "" when it is a result.)doc");

  m.def("lateral_stress_reason", &lateral_stress_reason, py::arg("mean_rel_error"), py::arg("max_rel_error"),
        R"doc(Why a shear whose lateral stress deviated from sigma3 by mean_rel_error on average (max_rel_error
at most; both |s_lateral/sigma3 - 1|) is not a constant-sigma3 result, as the native summary.json's
invalid_reasons says it (mean above the native tolerance, 10 %); "" when it is one.)doc");

  bind_simulation(m);
}
