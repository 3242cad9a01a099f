// Control between steps (docs/python.md, Control): walls moved or set in motion, grains placed or
// set in motion, an engine parameter changed, VTK frames written. Every call holds the
// Simulation's lock, refuses a failed Simulation, and checks its values before it changes
// anything, so a refused call leaves the scene as it was.
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <toml++/toml.h>

#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "core/output_target.hpp"
#include "core/state_io.hpp"
#include "run/engine_registry.hpp"
#include "run/runner.hpp"
#include "scene_lock.hpp"
#include "scene_source.hpp"
#include "simulation.hpp"

namespace clump2d::py_module {

namespace py = pybind11;

namespace {

// A finite number, |v| <= limit; `what` names it in the ValueError.
double checked_number(py::handle v, const std::string& what, double limit) {
  double d = 0.0;
  try {
    d = py::cast<double>(v);
  } catch (const py::cast_error&) {
    throw py::type_error(what + ": expected a number, got " + std::string(py::str(v.get_type().attr("__name__"))));
  }
  if (!std::isfinite(d)) throw py::value_error(what + " = " + std::to_string(d) + ": not finite");
  if (std::fabs(d) > limit) throw py::value_error(what + " = " + std::to_string(d) + ": beyond " + std::to_string(limit));
  return d;
}

Vec2 checked_vec2(py::handle v, const std::string& what, double limit) {
  const py::object seq = py::hasattr(v, "tolist") ? v.attr("tolist")() : py::reinterpret_borrow<py::object>(v);
  if (!py::isinstance<py::sequence>(seq) || py::isinstance<py::str>(seq) || py::len(seq) != 2)
    throw py::value_error(what + ": expected two numbers (x, y)");
  return {checked_number(seq[py::int_(0)], what + "[0]", limit), checked_number(seq[py::int_(1)], what + "[1]", limit)};
}

// The engine `engine` names: its index in the list, or its type.
std::size_t engine_index(const Scene& s, py::handle engine) {
  if (py::isinstance<py::str>(engine)) {
    const std::string type = engine.cast<std::string>();
    for (std::size_t i = 0; i < s.engines.size(); ++i)
      if (type == s.engines[i]->type()) return i;
    throw py::key_error("Simulation.set_param: the scene lists no engine '" + type + "'");
  }
  const long long i = py::cast<long long>(engine);
  if (i < 0 || i >= static_cast<long long>(s.engines.size()))
    throw py::index_error("Simulation.set_param: engine index " + std::to_string(i) + " out of range: the scene lists " +
                          std::to_string(s.engines.size()) + " engines");
  return static_cast<std::size_t>(i);
}

// The parameters the scene gave (not the defaults), as the dict values of a scene.
py::dict given_params(const ParamValues& old, const std::vector<ParamSpec>& specs) {
  py::dict given;
  for (const std::string& k : old.given_keys) {
    const ParamSpec* spec = nullptr;
    for (const ParamSpec& p : specs)
      if (p.name == k) spec = &p;
    if (old.numbers.count(k)) {
      const double v = old.numbers.at(k);
      if (spec && spec->kind == ParamKind::Integer) given[py::str(k)] = static_cast<long long>(v);
      else if (spec && spec->kind == ParamKind::Boolean) given[py::str(k)] = v != 0.0;
      else given[py::str(k)] = v;
    } else if (old.strings.count(k)) {
      given[py::str(k)] = old.strings.at(k);
    } else if (old.vectors.count(k)) {
      given[py::str(k)] = py::make_tuple(old.vectors.at(k).x, old.vectors.at(k).y);
    }
  }
  return given;
}

}  // namespace

void Simulation::refuse_edit(const char* what, bool structural) {
  refuse_if_failed(what);
  // An insertion or deletion changes the arrays' sizes, which the stepping call (a row's
  // trajectory, the guard's smallest radius) holds for the chunk it is in.
  if (structural && stepping_)
    throw std::runtime_error(std::string("Simulation.") + what +
                             ": not from inside a callback (the stepping call holds the arrays' sizes); call it "
                             "between step() calls");
}

void Simulation::mark_edited() {
  // Before setup the edit is part of the initial state the ledger starts from.
  if (set_up_ || resumed_) edited_ = true;
}

std::size_t Simulation::wall_index(py::handle key) {
  const std::vector<Wall>& walls = loaded_.scene.walls;
  if (py::isinstance<py::str>(key)) {
    const std::string name = key.cast<std::string>();
    for (std::size_t i = 0; i < walls.size(); ++i)
      if (walls[i].name == name) return i;
    std::string names;
    for (const Wall& w : walls) names += (names.empty() ? "" : ", ") + w.name;
    throw py::key_error("no wall '" + name + "'; the scene's walls: " + (names.empty() ? std::string("(none)") : names));
  }
  const long long i = py::cast<long long>(key);
  const long long n = static_cast<long long>(walls.size());
  if (i < -n || i >= n)
    throw py::index_error("wall index " + std::to_string(i) + " out of range: the scene has " + std::to_string(n) + " walls");
  return static_cast<std::size_t>(i < 0 ? i + n : i);
}

py::dict Simulation::wall_state(std::size_t i) {
  const SceneLock hold(lock_);
  const Wall& w = loaded_.scene.walls.at(i);
  py::dict d;
  d["name"] = w.name;
  d["point"] = py::make_tuple(w.point.x, w.point.y);
  d["normal"] = py::make_tuple(w.normal.x, w.normal.y);
  d["velocity"] = py::make_tuple(w.velocity.x, w.velocity.y);
  d["force"] = py::make_tuple(w.force.x, w.force.y);
  return d;
}

void Simulation::set_wall(std::size_t i, py::handle point, py::handle velocity) {
  const SceneLock hold(lock_);
  refuse_edit("set_wall", false);
  Wall& w = loaded_.scene.walls.at(i);
  const std::string name = "wall '" + w.name + "'";
  // Both checked before either is set. The reader's bound on coordinates; a speed that would step
  // the wall across the smallest element in one step is no boundary motion.
  std::optional<Vec2> p, v;
  if (!point.is_none()) p = checked_vec2(point, name + " point", kMaxCoordinate);
  if (!velocity.is_none()) v = checked_vec2(velocity, name + " velocity", 1e300);
  setup();
  if (v) {
    double r_min = INFINITY;
    for (double r : loaded_.scene.elements.radius) r_min = std::min(r_min, r);
    if (norm(*v) * loaded_.scene.dt > 0.5 * r_min)
      throw py::value_error(name + " velocity: moves " + std::to_string(norm(*v) * loaded_.scene.dt) +
                            " m per step, more than half the smallest element radius (" + std::to_string(r_min) +
                            " m): the runner's tunnelling limit");
    w.velocity = *v;
  }
  if (p) {
    book_user_work();
    w.point = *p;
    loaded_.scene.pairs_valid = false;  // the collider finds the wall's new neighbours
    mark_edited();
  }
}

void Simulation::set_grain(std::size_t i, const py::dict& fields, double max_overlap) {
  const SceneLock hold(lock_);
  refuse_edit("set_grain", false);
  GrainArrays& g = loaded_.scene.grains;
  if (i >= g.size())
    throw py::index_error("grain index " + std::to_string(i) + " out of range: the scene has " + std::to_string(g.size()) + " grains");
  if (!(max_overlap >= 0.0 && max_overlap <= 0.5)) throw py::value_error("max_overlap must be in [0, 0.5] (x the smaller radius)");
  const std::string name = "grain " + std::to_string(i);
  // Every value checked before any is written: a refused call changes nothing.
  struct Field {
    const char* key;
    std::vector<double>* v;
    double limit;
    bool position;
  } table[] = {{"x", &g.x, kMaxCoordinate, true},   {"y", &g.y, kMaxCoordinate, true}, {"theta", &g.theta, 1e15, true},
               {"vx", &g.vx, 1e300, false},        {"vy", &g.vy, 1e300, false},       {"omega", &g.omega, 1e300, false}};
  std::vector<std::pair<std::vector<double>*, double>> writes;
  bool moves = false;
  for (auto item : fields) {
    const std::string key = py::str(item.first);
    const Field* f = nullptr;
    for (const Field& t : table)
      if (key == t.key) f = &t;
    if (!f) throw py::type_error("Simulation.set_grain: unknown field '" + key + "' (x, y, theta, vx, vy, omega)");
    if (item.second.is_none()) continue;
    writes.emplace_back(f->v, checked_number(item.second, name + " " + key, f->limit));
    moves = moves || f->position;
  }
  setup();
  book_user_work();  // what the views changed before, booked apart from this edit
  std::vector<std::pair<std::vector<double>*, double>> kept;
  for (auto& [v, value] : writes) kept.emplace_back(v, (*v)[i]);
  for (auto& [v, value] : writes) (*v)[i] = value;
  Scene& s = loaded_.scene;
  s.update_element_positions(i);
  auto undo = [&] {
    for (auto& [v, value] : kept) (*v)[i] = value;
    s.update_element_positions(i);
  };
  std::string with;
  if (moves && worst_overlap(i, with) > max_overlap) {
    const double ov = worst_overlap(i, with);
    undo();
    throw py::value_error(name + ": the new position overlaps " + with + " by " + std::to_string(ov) +
                          " x the smaller element radius, above max_overlap = " + std::to_string(max_overlap));
  }
  // The tunnelling guard's limit, checked here so that a write is refused instead of failing the
  // Simulation at the next step.
  double reach = 0.0, r_min = INFINITY;
  const int e0 = g.first_element[i], e1 = e0 + g.element_count[i];
  for (int e = e0; e < e1; ++e) reach = std::max(reach, std::hypot(s.elements.ox[e], s.elements.oy[e]));
  for (double r : s.elements.radius) r_min = std::min(r_min, r);
  const double step = (std::hypot(g.vx[i], g.vy[i]) + std::fabs(g.omega[i]) * reach) * s.dt;
  if (step > 0.5 * r_min) {
    undo();
    throw py::value_error(name + ": the velocity moves an element " + std::to_string(step) +
                          " m per step, more than half the smallest element radius (" + std::to_string(r_min) +
                          " m): the runner's tunnelling limit");
  }
  if (moves) {
    s.pairs_valid = false;  // the collider finds the grain's new neighbours
    mark_edited();
  }
  book_user_work();
}

double Simulation::worst_overlap(std::size_t g, std::string& with) const {
  // Brute force over every element (an edit is one grain, not a step): the deepest overlap of
  // grain g's elements with another grain's element (nearest periodic image) or with a wall.
  const Scene& s = loaded_.scene;
  const ElementArrays& el = s.elements;
  const int e0 = s.grains.first_element[g], e1 = e0 + s.grains.element_count[g];
  const bool periodic = s.cell.periodic;
  const Mat2 hinv = periodic ? s.cell.h.inverse() : Mat2::identity();
  double worst = 0.0;
  for (int e = e0; e < e1; ++e) {
    for (std::size_t f = 0; f < el.size(); ++f) {
      if (el.grain[f] == static_cast<int>(g)) continue;
      Vec2 d{el.wx[f] - el.wx[e], el.wy[f] - el.wy[e]};
      if (periodic) {
        const Vec2 r = hinv * d;
        d = d - s.image_offset(static_cast<int>(std::lround(r.x)), static_cast<int>(std::lround(r.y)));
      }
      const double ratio = (el.radius[e] + el.radius[f] - norm(d)) / std::min(el.radius[e], el.radius[f]);
      if (ratio > worst) {
        worst = ratio;
        with = "grain " + std::to_string(el.grain[f]);
      }
    }
    for (const Wall& w : s.walls) {
      const double ratio = (el.radius[e] - dot(Vec2{el.wx[e], el.wy[e]} - w.point, w.normal)) / el.radius[e];
      if (ratio > worst) {
        worst = ratio;
        with = "wall '" + w.name + "'";
      }
    }
  }
  return worst;
}

py::list Simulation::engine_list() {
  const SceneLock hold(lock_);
  py::list out;
  const py::list listed = state()["engines"];
  for (std::size_t i = 0; i < listed.size(); ++i) {
    py::dict d = listed[i];
    d["index"] = i;
    out.append(d);
  }
  return out;
}

void Simulation::resetup_engines() {
  // The stiffness hints are maxima over the listed laws (contact_law.hpp): from zero again, so a
  // lowered kn lowers the critical timestep and the guards' floors too.
  loaded_.scene.stiffness = StiffnessHint{};
  setup_engines(loaded_.scene, false);
}

void Simulation::set_param(py::handle engine, const std::string& key, py::handle value) {
  const SceneLock hold(lock_);
  refuse_edit("set_param", true);
  Scene& s = loaded_.scene;
  const std::size_t index = engine_index(s, engine);
  const EngineInfo* info = find_engine(s.engines[index]->type());
  const std::vector<ParamSpec> specs = info->params();
  // The keys the scene gave, with this one replaced, read as the reader reads an [[engine]] table:
  // the same unknown-key, type, bound and cross-key rules, and an InputError naming engine and key.
  py::dict given = given_params(s.engines[index]->params(), specs);
  given[py::str(key)] = value;
  const std::string origin = "Simulation.set_param";
  const std::string prefix = "engine[" + std::to_string(index) + "]." + info->name + ".";
  const toml::table table = scene_table(given, origin, prefix);
  ParamValues changed = parse_params(table, specs, origin, prefix);
  setup();
  book_user_work();
  // As `clump2d run --resume` does with a checkpoint, in memory: every engine saves its state, is
  // built again from its parameters (this one from the new ones) and gets its state back, then all
  // are set up. An engine whose setup refuses the new value (a timestep above the stability limit)
  // leaves the engines as they were: the old ones are built and set up again the same way.
  std::vector<std::string> saved, types;
  std::vector<ParamValues> params;
  for (const auto& e : s.engines) {
    StateWriter w;
    e->save_state(w);
    saved.push_back(w.buffer());
    types.emplace_back(e->type());
    params.push_back(e->params());
  }
  auto rebuild = [&](std::size_t at, const ParamValues& with) {
    std::vector<std::unique_ptr<Engine>> fresh;
    for (std::size_t i = 0; i < types.size(); ++i) {
      std::unique_ptr<Engine> e;
      try {
        e = find_engine(types[i])->create(i == at ? with : params[i]);
      } catch (const InputError&) {
        throw;
      } catch (const std::exception& err) {
        throw InputError(origin, prefix + key, err.what());
      }
      StateReader r(saved[i], origin);
      e->load_state(r);
      fresh.push_back(std::move(e));
    }
    return fresh;
  };
  std::vector<std::unique_ptr<Engine>> fresh = rebuild(index, changed);  // a constructor's refusal changes nothing
  s.engines = std::move(fresh);
  try {
    resetup_engines();
  } catch (const std::exception& e) {
    s.engines = rebuild(types.size(), ParamValues{});
    resetup_engines();
    // Named by the parameter that made the setup refuse (as a scene file's key would be).
    const auto* input = dynamic_cast<const InputError*>(&e);
    throw InputError(origin, prefix + key, std::string("the engines' setup refuses the new value: ") +
                                               (input ? input->key() + ": " + input->reason() : std::string(e.what())) +
                                               "; the engines are as they were");
  }
  loaded_.pipeline.at(index) = std::string(info->name) + "(" + s.engines[index]->params().describe() + ")";
  mark_edited();  // a stiffness changes the energy stored in the springs now
  remember_kinetic();
}

void Simulation::write_vtk(const std::string& dir) {
  const SceneLock hold(lock_);
  refuse_if_failed("write_vtk");
  refuse_non_finite_state("write_vtk");
  namespace fs = std::filesystem;
  const fs::path d = fs::absolute(dir);
  std::error_code ec;
  // The run's output rules (core/output_target.hpp): the directory itself, its vtk/ folder, the
  // collections and this frame's files replace only what is absent or a regular file.
  const fs::file_status st = fs::symlink_status(d, ec);
  if (fs::is_symlink(st) || (fs::exists(st) && !fs::is_directory(st)))
    throw InputError(d.string(), "dir", "exists and is not a directory (a link, a device, a pipe, a file): nothing written");
  const fs::file_status vst = fs::symlink_status(d / "vtk", ec);
  if (fs::is_symlink(vst) || (fs::exists(vst) && !fs::is_directory(vst)))
    throw InputError((d / "vtk").string(), "dir", "exists and is not a directory: nothing written");
  char step[32];
  std::snprintf(step, sizeof step, "%012lld", static_cast<long long>(loaded_.scene.step));
  for (const char* set : {"elements", "grains", "contacts", "boundary"}) {
    check_output_target(d / (std::string("vtk_") + set + ".pvd"), "", "dir");
    check_output_target(d / "vtk" / (std::string(set) + "_" + step + ".vtp"), "", "dir");
  }
  auto& series = vtk_series_[d.string()];
  if (!series) series = std::make_unique<VtkSeries>(d, 1);
  series->write(loaded_.scene, {});
}

}  // namespace clump2d::py_module
