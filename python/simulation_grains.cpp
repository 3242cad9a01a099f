// Grains inserted and deleted between steps (docs/python.md, Control), and the numpy views' memory
// across such a change of size.
//
// Views: grains and elements hand out numpy arrays that point into the Scene's vectors. An
// insertion reallocates them and a deletion shifts them, so a view taken before would point at
// freed memory or at another grain. Every view of one generation shares one owner object (a
// capsule holding a ViewGeneration, which keeps the Simulation alive). Before the arrays change
// size, the generation takes the vectors the views point at (a move keeps their buffers) and the
// scene continues on copies: the old views stay valid, frozen at the state before the change, and
// their writeable arrays become read-only, so a write into one raises instead of being lost. The
// frozen copy is freed with the last view of its generation.
#include <pybind11/stl.h>

#include <cmath>
#include <limits>

#include "core/grain_fields.hpp"
#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "geometry/disc_union.hpp"
#include "run/engine_registry.hpp"
#include "scene_lock.hpp"
#include "shapes/assembly.hpp"
#include "simulation.hpp"

namespace clump2d::py_module {

namespace py = pybind11;

struct Simulation::ViewGeneration {
  Simulation* sim = nullptr;
  py::object owner;      // the Simulation, kept alive by its views
  PyObject* capsule = nullptr;
  GrainArrays grains;    // the arrays this generation's views point at, once retired
  ElementArrays elements;
  std::vector<py::weakref> writeable;  // the generation's writeable views (vx, vy, omega)
};

py::object Simulation::view_owner(py::handle self) {
  if (views_) return py::reinterpret_borrow<py::object>(views_->capsule);
  auto* g = new ViewGeneration;
  g->sim = this;
  g->owner = py::reinterpret_borrow<py::object>(self);
  py::capsule c(g, [](void* p) {
    auto* gen = static_cast<ViewGeneration*>(p);
    if (gen->sim->views_ == gen) gen->sim->views_ = nullptr;
    delete gen;
  });
  g->capsule = c.ptr();  // borrowed: the capsule lives while a view (or the caller's reference) does
  views_ = g;
  return c;
}

void Simulation::note_writeable(py::handle array) { views_->writeable.emplace_back(py::weakref(array)); }

void Simulation::retire_views() {
  if (!views_) return;
  ViewGeneration* g = views_;
  Scene& s = loaded_.scene;
  GrainArrays grains = s.grains;
  ElementArrays elements = s.elements;
  g->grains = std::move(s.grains);
  g->elements = std::move(s.elements);
  s.grains = std::move(grains);
  s.elements = std::move(elements);
  for (py::weakref& w : g->writeable) {
    py::object a = w();
    if (!a.is_none()) a.attr("setflags")(py::arg("write") = false);
  }
  g->writeable.clear();
  views_ = nullptr;  // the next views are a new generation, on the scene's new vectors
}

namespace {

template <class T>
void erase_at(std::vector<T>& v, std::size_t i) {
  v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
}
template <class T>
void erase_range(std::vector<T>& v, std::size_t from, std::size_t n) {
  v.erase(v.begin() + static_cast<std::ptrdiff_t>(from), v.begin() + static_cast<std::ptrdiff_t>(from + n));
}

// Removes grain i, its elements, and every element pair and wall pair of those elements with its
// history row; the later grains and elements move down (the pair lists keep their order).
void erase_grain(Scene& s, std::size_t i) {
  GrainArrays& g = s.grains;
  const int e0 = g.first_element[i], n = g.element_count[i];
  for (const GrainField& f : grain_fields()) visit_field(f, g, [i](auto& v) { erase_at(v, i); });  // core/grain_fields.hpp
  for (std::size_t j = i; j < g.size(); ++j) g.first_element[j] -= n;
  ElementArrays& el = s.elements;
  const auto from = static_cast<std::size_t>(e0), count = static_cast<std::size_t>(n);
  erase_range(el.grain, from, count);
  for (auto* v : {&el.ox, &el.oy, &el.radius, &el.wx, &el.wy}) erase_range(*v, from, count);
  for (int& owner : el.grain)
    if (owner > static_cast<int>(i)) --owner;
  const std::size_t stride = s.history_layout.stride();
  auto gone = [&](int e) { return e >= e0 && e < e0 + n; };
  auto moved = [&](int e) { return e >= e0 + n ? e - n : e; };
  std::size_t kept = 0;
  for (std::size_t p = 0; p < s.pairs.size(); ++p) {
    ElementPair pair = s.pairs[p];
    if (gone(pair.a) || gone(pair.b)) continue;
    pair.a = moved(pair.a);
    pair.b = moved(pair.b);
    s.pairs[kept] = pair;
    std::copy_n(s.pair_history.begin() + static_cast<std::ptrdiff_t>(p * stride), stride,
                s.pair_history.begin() + static_cast<std::ptrdiff_t>(kept * stride));
    ++kept;
  }
  s.pairs.resize(kept);
  s.pair_history.resize(kept * stride);
  kept = 0;
  for (std::size_t p = 0; p < s.wall_pairs.size(); ++p) {
    WallPair pair = s.wall_pairs[p];
    if (gone(pair.element)) continue;
    pair.element = moved(pair.element);
    s.wall_pairs[kept] = pair;
    std::copy_n(s.wall_pair_history.begin() + static_cast<std::ptrdiff_t>(p * stride), stride,
                s.wall_pair_history.begin() + static_cast<std::ptrdiff_t>(kept * stride));
    ++kept;
  }
  s.wall_pairs.resize(kept);
  s.wall_pair_history.resize(kept * stride);
  s.pairs_changed();
  s.pairs_valid = false;
}

// The reader's rules for one [[grain]]'s elements (scene_reader.cpp read_elements).
std::vector<Circle> checked_circles(py::handle circles) {
  const py::object seq = py::hasattr(circles, "tolist") ? circles.attr("tolist")() : py::reinterpret_borrow<py::object>(circles);
  if (!py::isinstance<py::sequence>(seq) || py::isinstance<py::str>(seq) || py::len(seq) == 0)
    throw py::value_error("Simulation.add_grain: circles must be a non-empty sequence of [x, y, r] (m)");
  if (py::len(seq) > kMaxElementsPerGrain)
    throw py::value_error("Simulation.add_grain: " + std::to_string(py::len(seq)) + " circles in one grain, above the limit of " +
                          std::to_string(kMaxElementsPerGrain) + " (core/input_file.hpp)");
  std::vector<Circle> out;
  for (std::size_t i = 0; i < py::len(seq); ++i) {
    const py::object c = seq[py::int_(i)];
    const std::string k = "circles[" + std::to_string(i) + "]";
    if (!py::isinstance<py::sequence>(c) || py::len(c) != 3) throw py::value_error("Simulation.add_grain: " + k + ": expected [x, y, r] in metres");
    double v[3];
    for (int j = 0; j < 3; ++j) {
      try {
        v[j] = py::cast<double>(c[py::int_(j)]);
      } catch (const py::cast_error&) {
        throw py::value_error("Simulation.add_grain: " + k + ": expected numbers [x, y, r]");
      }
      if (!std::isfinite(v[j]) || std::fabs(v[j]) > kMaxCoordinate)
        throw py::value_error("Simulation.add_grain: " + k + ": " + std::to_string(v[j]) + " is not finite or beyond 1e6 m");
    }
    if (!(v[2] > 0.0)) throw py::value_error("Simulation.add_grain: " + k + ": radius must be positive");
    out.push_back({v[0], v[1], v[2]});
  }
  return out;
}

double placement_value(const py::dict& d, const char* key, double fallback, double limit) {
  if (!d.contains(key) || d[key].is_none()) return fallback;
  double v = 0.0;
  try {
    v = d[key].cast<double>();
  } catch (const py::cast_error&) {
    throw py::type_error(std::string("Simulation.add_grain: ") + key + ": expected a number");
  }
  if (!std::isfinite(v) || std::fabs(v) > limit)
    throw py::value_error(std::string("Simulation.add_grain: ") + key + " = " + std::to_string(v) + ": not finite or beyond " +
                          std::to_string(limit));
  return v;
}

}  // namespace

void Simulation::refuse_structural_edit(const char* what) {
  refuse_edit(what, true);
  // A protocol keeps per-grain and per-stage state (the driven layer, the strain reference, the
  // specimen's grains) that a change of the grain list would silently break.
  for (const auto& e : loaded_.scene.engines)
    if (std::string(find_engine(e->type())->category) == "controller")
      throw py::value_error(std::string("Simulation.") + what + ": the scene lists the protocol " + e->type() +
                            ", whose stages keep per-grain state; grains are inserted or deleted only in scenes without "
                            "a protocol");
}

int Simulation::add_grain(py::handle circles, py::handle shape, const py::dict& placement, double max_overlap) {
  const SceneLock hold(lock_);
  refuse_structural_edit("add_grain");
  Scene& s = loaded_.scene;
  if (circles.is_none() == shape.is_none()) throw py::value_error("Simulation.add_grain: give circles or shape, not both or neither");
  if (!(max_overlap >= 0.0 && max_overlap <= 0.5)) throw py::value_error("Simulation.add_grain: max_overlap must be in [0, 0.5]");
  for (auto item : placement) {
    const std::string k = py::str(item.first);
    if (k != "x" && k != "y" && k != "angle" && k != "vx" && k != "vy" && k != "omega" && k != "density")
      throw py::type_error("Simulation.add_grain: unknown field '" + k + "' (x, y, angle, vx, vy, omega, density)");
    if (!shape.is_none() || (k != "x" && k != "y" && k != "angle")) continue;
    throw py::type_error("Simulation.add_grain: '" + k + "' places a shape; circles are given where they are");
  }
  std::vector<Circle> world;
  int type = -1;
  if (!circles.is_none()) {
    world = checked_circles(circles);
  } else {
    const auto& names = s.grain_type_names;
    if (py::isinstance<py::str>(shape)) {
      const std::string name = shape.cast<std::string>();
      for (std::size_t t = 0; t < names.size(); ++t)
        if (names[t] == name) type = static_cast<int>(t);
    } else {
      type = py::cast<int>(shape);
    }
    if (!loaded_.assembly || type < 0 || static_cast<std::size_t>(type) >= loaded_.assembly->types.size())
      throw py::index_error("Simulation.add_grain: no shape " + std::string(py::str(shape)) + "; the assembly has " +
                            std::to_string(loaded_.assembly ? loaded_.assembly->types.size() : 0) +
                            " (state()['grain_type_names'] names them)");
    const double x = placement_value(placement, "x", 0.0, kMaxCoordinate), y = placement_value(placement, "y", 0.0, kMaxCoordinate);
    const double a = placement_value(placement, "angle", 0.0, 1e15), c = std::cos(a), sn = std::sin(a);
    for (const Circle& e : loaded_.assembly->types[static_cast<std::size_t>(type)].circles)
      world.push_back({x + c * e.x - sn * e.y, y + sn * e.x + c * e.y, e.r});
  }
  if (s.elements.size() + world.size() > kMaxElements)
    throw py::value_error("Simulation.add_grain: " + std::to_string(s.elements.size() + world.size()) +
                          " elements in the scene, above the limit of " + std::to_string(kMaxElements) + " (core/input_file.hpp)");
  const double rho = placement_value(placement, "density", s.density, 1e300);
  if (!(rho > 0.0)) throw py::value_error("Simulation.add_grain: density must be positive");
  const double vx = placement_value(placement, "vx", 0.0, 1e300), vy = placement_value(placement, "vy", 0.0, 1e300);
  const double omega = placement_value(placement, "omega", 0.0, 1e300);
  setup();
  book_user_work();
  retire_views();
  const auto g = static_cast<std::size_t>(s.add_grain(world, rho, type));
  auto undo = [&](const std::string& why) {
    erase_grain(s, g);
    throw py::value_error("Simulation.add_grain: " + why);
  };
  for (double v : {s.grains.mass[g], s.grains.inertia[g], s.grains.inv_mass[g], s.grains.inv_inertia[g]})
    if (!std::isfinite(v) || !(v >= std::numeric_limits<double>::min()))
      undo("mass and polar inertia are not representable (radii and density too small or too large)");
  s.grains.vx[g] = vx;
  s.grains.vy[g] = vy;
  s.grains.omega[g] = omega;
  std::string with;
  if (const double ov = worst_overlap(g, with); ov > max_overlap)
    undo("the grain overlaps " + with + " by " + std::to_string(ov) + " x the smaller element radius, above max_overlap = " +
         std::to_string(max_overlap));
  try {
    resetup_engines();  // the collider's range (a larger element), the critical timestep (a lighter grain)
  } catch (...) {
    erase_grain(s, g);
    resetup_engines();
    throw;
  }
  mark_edited();
  book_user_work();  // its kinetic energy is work put in from outside
  return static_cast<int>(g);
}

void Simulation::remove_grain(std::size_t i) {
  const SceneLock hold(lock_);
  refuse_structural_edit("remove_grain");
  Scene& s = loaded_.scene;
  if (i >= s.grains.size())
    throw py::index_error("Simulation.remove_grain: grain index " + std::to_string(i) + " out of range: the scene has " +
                          std::to_string(s.grains.size()) + " grains");
  if (s.grains.size() == 1) throw py::value_error("Simulation.remove_grain: the last grain (a scene has at least one)");
  setup();
  book_user_work();
  retire_views();
  erase_grain(s, i);
  resetup_engines();
  mark_edited();
  book_user_work();  // its kinetic energy leaves the system: negative work
}

}  // namespace clump2d::py_module
