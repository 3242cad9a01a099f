// Control between steps (docs/python.md, Control): walls moved or set in motion, grains placed or
// set in motion (engine parameters: simulation_params.cpp; grains inserted and deleted:
// simulation_grains.cpp; VTK frames: simulation_vtk.cpp). Every call holds the Simulation's lock,
// refuses a failed Simulation, and checks its values before it changes anything, so a refused
// call leaves the scene as it was.
#include <pybind11/stl.h>

#include <cmath>

#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "run/runner.hpp"
#include "scene_lock.hpp"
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

}  // namespace clump2d::py_module
