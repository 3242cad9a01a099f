#include "run/scene_reader.hpp"
#include "run/wall_box.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <toml++/toml.h>

#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "core/sha256.hpp"
#include "core/spatial_order.hpp"
#include "geometry/disc_union.hpp"
#include "run/engine_registry.hpp"
#include "shapes/assembly.hpp"

namespace clump2d {

std::vector<ParamSpec> scene_section_specs() {
  return {
      choice("name", "scene", {}, "name of the case, copied to summary.json"),
      integer("seed", 1, 0, 9.2e18, "a label recorded in summary.json and the export; the assembly draw has its own [assembly] seed"),
      positive("thickness", "m", 1.0, "slab thickness t: totals = per-unit-thickness values * t (3-D mappings)"),
      positive("density", "kg/m^3", 2000.0, "grain density rho (mass per unit thickness = rho * area)"),
      optional_number("dt", "s", 1e-300, 1e300, "fixed timestep; absent = set by a critical_timestep engine"),
      integer("steps", std::nullopt, 1, 9.2e18, "maximum number of steps (a protocol may stop earlier)"),
      integer("output_interval", 100, 1, 9.2e18, "steps between rows of series.csv"),
      integer("checkpoint_interval", 0, 0, 9.2e18, "steps between checkpoints in the output directory (0 = none)"),
      integer("progress_interval", 0, 0, 9.2e18, "steps between plain progress lines off a terminal (0 = every 10 %)"),
      boolean("snapshots", true, "write VTK + state snapshots at the end of each stage"),
      integer("vtk_interval", 0, 0, 9.2e18,
              "steps between VTK XML frames: vtk/<dataset>_<step>.vtp and the time series vtk_<dataset>.pvd for "
              "ParaView (datasets elements, grains, contacts, boundary; 0 = none)"),
      boolean("allow_initial_overlap", false, "accept grains that overlap at step 0 (else an error)"),
      boolean("allow_unstable_dt", false,
              "accept a timestep above the stability limit (stability tests): a fixed dt at which one contact of the "
              "lightest free grain is unstable, or a critical_timestep safety > 1 (else an error)"),
      choice("grain_order", "as_given", {"as_given", "spatial"},
             "grain ids: as_given (the order of [[grain]] then [assembly]) or spatial (renumbered in bands one grain "
             "spacing high, x within a band: faster pair passes on large assemblies; also applied to a state loaded "
             "with --from)"),
  };
}

std::vector<ParamSpec> cell_section_specs() {
  // size may be absent (taken from the [assembly]), so it is optional with no default.
  ParamSpec size = vector2("size", "m", std::nullopt, "cell edge lengths [Lx, Ly] (absent: from the assembly)");
  size.optional_no_default = true;
  return {boolean("periodic", true, "periodic boundary in x and y"), size};
}

std::vector<ParamSpec> wall_section_specs() {
  return {
      choice("name", "", {}, "wall name (left/right/bottom/top are the biaxial box walls)"),
      vector2("point", "m", std::nullopt, "a point on the wall line"),
      vector2("normal", "-", std::nullopt, "normal pointing into the grains (normalised on reading)"),
      vector2("velocity", "m/s", Vec2{0.0, 0.0}, "prescribed wall velocity (a servo may change it)"),
      // Documented here for `clump2d help scene`; an entry with box is read by wall_box_specs().
      optional_number("box", "m", 0.0, kMaxCoordinate,
                      "instead of the keys above: four walls left, right, bottom, top this far outside the grains' "
                      "bounding box (run/wall_box.hpp; not in a periodic cell)"),
  };
}

std::vector<ParamSpec> grain_section_specs() {
  return {
      vector2("velocity", "m/s", Vec2{0.0, 0.0}, "initial centroid velocity"),
      number("spin", "rad/s", 0.0, -1e300, 1e300, "initial angular velocity"),
      optional_number("density", "kg/m^3", 1e-300, 1e300, "grain density (absent: [scene] density)"),
      choice("blocked", "", {"", "x", "y", "r", "xy", "xr", "yr", "xyr"},
             "blocked degrees of freedom: x, y translation, r rotation (velocity kept as given)"),
      number("angle", "rad", 0.0, -1e300, 1e300, "initial rotation of the grain about its centroid"),
  };
}

namespace {

const toml::table* sub_table(const toml::table& root, const char* key, const std::string& file) {
  const toml::node* n = root.get(key);
  if (!n) return nullptr;
  const toml::table* t = n->as_table();
  if (!t) throw InputError(file, key, "expected a table [" + std::string(key) + "]");
  return t;
}

const toml::array* sub_array(const toml::table& root, const char* key, const std::string& file) {
  const toml::node* n = root.get(key);
  if (!n) return nullptr;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables()) throw InputError(file, key, "expected an array of tables [[" + std::string(key) + "]]");
  return a;
}

std::vector<Circle> read_elements(const toml::node& node, const std::string& file, const std::string& key) {
  const toml::array* arr = node.as_array();
  if (!arr || arr->empty()) throw InputError(file, key, "expected a non-empty array of [x, y, r] triples (m)");
  if (arr->size() > kMaxElementsPerGrain)
    throw InputError(file, key, std::to_string(arr->size()) + " elements in one grain, above the limit of " +
                                    std::to_string(kMaxElementsPerGrain) + " (core/input_file.hpp)");
  std::vector<Circle> out;
  out.reserve(arr->size());
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::array* t = arr->get(i)->as_array();
    const std::string k = key + "[" + std::to_string(i) + "]";
    if (!t || t->size() != 3) throw InputError(file, k, "expected [x, y, r] in metres");
    double v[3];
    for (int j = 0; j < 3; ++j) {
      const toml::node* e = t->get(static_cast<std::size_t>(j));
      if (auto d = e->value_exact<double>()) v[j] = *d;
      else if (auto n = e->value_exact<int64_t>()) v[j] = static_cast<double>(*n);
      else throw InputError(file, k, "expected numbers [x, y, r]");
      if (!std::isfinite(v[j])) throw InputError(file, k, "value is not finite");
    }
    if (!(v[2] > 0.0)) throw InputError(file, k, "element radius must be positive, got " + std::to_string(v[2]));
    for (double c : v)
      if (std::fabs(c) > kMaxCoordinate)
        throw InputError(file, k, "coordinate or radius beyond 1e6 m (double rounding would eat the element's offsets)");
    out.push_back({v[0], v[1], v[2]});
  }
  return out;
}

// A grain whose mass or inertia is zero, subnormal or infinite (radii of 1e-200 m, a density of
// 1e308) would move with an infinite or zero inverse mass: NaN from the first step, or not at all.
void check_grain_mass(const Scene& s, int g, const std::string& file, const std::string& key) {
  const GrainArrays& gr = s.grains;
  for (double v : {gr.mass[g], gr.inertia[g], gr.inv_mass[g], gr.inv_inertia[g]})
    if (!std::isfinite(v) || !(v >= std::numeric_limits<double>::min())) {
      std::ostringstream o;
      o << "mass " << gr.mass[g] << " kg/m and polar inertia " << gr.inertia[g]
        << " kg m are not representable (element radii and density too small or too large)";
      throw InputError(file, key, o.str());
    }
}

// Largest overlap between elements of different grains, relative to the smaller radius; O(N) with
// a uniform grid of the largest diameter.
double initial_overlap(const Scene& s, int& ga, int& gb) {
  const auto& el = s.elements;
  const std::size_t n = el.size();
  if (n < 2) return 0.0;
  double rmax = 0.0, x0 = el.wx[0], x1 = x0, y0 = el.wy[0], y1 = y0;
  for (std::size_t e = 0; e < n; ++e) {
    rmax = std::max(rmax, el.radius[e]);
    x0 = std::min(x0, el.wx[e]);
    x1 = std::max(x1, el.wx[e]);
    y0 = std::min(y0, el.wy[e]);
    y1 = std::max(y1, el.wy[e]);
  }
  const double cs = 2.0 * rmax;
  const long long cap = static_cast<long long>(std::sqrt(4.0 * static_cast<double>(n))) + 1;
  // Open domain: cells tile the elements' bounding box. Periodic cell: cells tile the unit square of
  // reduced coordinates and neighbours wrap, so overlaps through the boundary are found too. Either
  // way a cell is at least `cs` wide (floor, not floor + 1, else overlaps two cells apart are missed).
  const bool periodic = s.cell.periodic;
  const Mat2 hinv = periodic ? s.cell.h.inverse() : Mat2::identity();
  double span_x = x1 - x0, span_y = y1 - y0;
  if (periodic) {
    const Mat2& h = s.cell.h;
    span_x = std::fabs(h.det()) / std::hypot(h.xy, h.yy);  // distance between the cell's edges
    span_y = std::fabs(h.det()) / std::hypot(h.xx, h.yx);
  }
  const long long nx = std::clamp(static_cast<long long>(span_x / cs), 1LL, cap);
  const long long ny = std::clamp(static_cast<long long>(span_y / cs), 1LL, cap);
  const double sx = (x1 - x0) / static_cast<double>(nx) + 1e-300, sy = (y1 - y0) / static_cast<double>(ny) + 1e-300;
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nx * ny));
  auto cell_of = [&](std::size_t e, long long& cx, long long& cy) {
    if (periodic) {
      const Vec2 r = hinv * Vec2{el.wx[e], el.wy[e]};
      cx = std::min(nx - 1, static_cast<long long>((r.x - std::floor(r.x)) * static_cast<double>(nx)));
      cy = std::min(ny - 1, static_cast<long long>((r.y - std::floor(r.y)) * static_cast<double>(ny)));
      return;
    }
    cx = std::clamp(static_cast<long long>((el.wx[e] - x0) / sx), 0LL, nx - 1);
    cy = std::clamp(static_cast<long long>((el.wy[e] - y0) / sy), 0LL, ny - 1);
  };
  for (std::size_t e = 0; e < n; ++e) {
    long long cx, cy;
    cell_of(e, cx, cy);
    cells[static_cast<std::size_t>(cy * nx + cx)].push_back(static_cast<int>(e));
  }
  // Periodic with fewer than 3 cells in a direction: visit each wrapped neighbour cell once.
  const long long dx_lo = periodic && nx < 3 ? 0 : -1, dx_hi = periodic && nx < 2 ? 0 : 1;
  const long long dy_lo = periodic && ny < 3 ? 0 : -1, dy_hi = periodic && ny < 2 ? 0 : 1;
  double worst = 0.0;
  for (std::size_t e = 0; e < n; ++e) {
    long long cx, cy;
    cell_of(e, cx, cy);
    for (long long dy = dy_lo; dy <= dy_hi; ++dy)
      for (long long dx = dx_lo; dx <= dx_hi; ++dx) {
        long long bx = cx + dx, by = cy + dy;
        if (periodic) {
          bx = (bx + nx) % nx;
          by = (by + ny) % ny;
        } else if (bx < 0 || bx >= nx || by < 0 || by >= ny) {
          continue;
        }
        for (int f : cells[static_cast<std::size_t>(by * nx + bx)]) {
          if (static_cast<std::size_t>(f) <= e || el.grain[f] == el.grain[e]) continue;
          Vec2 d{el.wx[f] - el.wx[e], el.wy[f] - el.wy[e]};
          if (periodic) {  // nearest image
            const Vec2 r = hinv * d;
            d = d - s.image_offset(static_cast<int>(std::lround(r.x)), static_cast<int>(std::lround(r.y)));
          }
          const double ov = el.radius[e] + el.radius[f] - norm(d);
          const double rel = ov / std::min(el.radius[e], el.radius[f]);
          if (rel > worst) {
            worst = rel;
            ga = el.grain[e];
            gb = el.grain[f];
          }
        }
      }
  }
  return worst;
}

// Structural checks of the engine list: lists that run without error but do silent physics (a
// law that never sees a pair, forces added after the integration, two laws on every contact).
void check_engine_list(const Scene& s, const std::string& file, bool dt_given) {
  struct Listed {
    std::string type, category;
    std::size_t index;
  };
  std::vector<Listed> list;
  for (std::size_t i = 0; i < s.engines.size(); ++i) {
    const std::string t = s.engines[i]->type();
    list.push_back({t, find_engine(t)->category, i});
  }
  auto key = [](const Listed& e) { return "engine[" + std::to_string(e.index) + "].type"; };
  auto at = [](const Listed& e) { return e.type + " (engine[" + std::to_string(e.index) + "])"; };
  const Listed *collider = nullptr, *law = nullptr, *integrator = nullptr, *timestepper = nullptr, *protocol = nullptr;
  int integrators = 0;
  for (const Listed& e : list) {
    for (const Listed& f : list)
      if (f.index < e.index && f.type == e.type)
        throw InputError(file, key(e), "'" + e.type + "' is listed twice (engine[" + std::to_string(f.index) + "] and engine[" +
                                           std::to_string(e.index) + "]): every listed engine acts, so a law's stiffness or a "
                                           "damping would count twice; list each engine once");
    if (e.category == "law") {
      if (law)
        throw InputError(file, key(e), "two contact laws, " + at(*law) + " and " + at(e) +
                                           ", would both act on every contact (the stiffness doubles); list one");
      if (!collider)
        throw InputError(file, key(e), "contact law " + at(e) + " has no collider listed before it: it would act on no "
                                           "pair (list verlet_collider first, as every step finds the pairs before the law)");
      law = &e;
    }
    if (e.type == "contact_dashpot" && !law)
      throw InputError(file, key(e), "contact_dashpot damps the contacts of a law listed before it; none is");
    if (e.category == "moment" && !law)
      throw InputError(file, key(e), at(e) + " adds moments at the contacts of a law listed before it; none is");
    if (e.category == "moment" && timestepper)
      throw InputError(file, key(e), at(e) + " is listed after " + at(*timestepper) + ", which sets dt at its setup before "
                                         "the moment spring is known (its stiffness can set the stability limit); list it "
                                         "before the timestep engine");
    // Each protocol drives the cell (or the walls) and stops the run on its own strain: two would
    // both set the velocity gradient, the last one listed winning, and each judge a test it did not run.
    if (e.category == "controller") {
      if (protocol)
        throw InputError(file, key(e), "two protocols, " + at(*protocol) + " and " + at(e) + ", would both drive the "
                                           "boundary (the one listed last overrides the other's strain rates every step) "
                                           "and each judge the run by its own test; list one protocol per scene");
      protocol = &e;
    }
    if (e.category == "collider") collider = &e;
    if (e.category == "timestep") timestepper = &e;
    if (e.category == "integrator") {
      ++integrators;
      integrator = &e;
    }
    if ((e.category == "law" || e.category == "moment" || e.category == "damping" || e.category == "field") && integrator)
      throw InputError(file, key(e), at(e) + " is listed after the integrator " + at(*integrator) +
                                         ": forces are reset at the start of every step, so forces added after the "
                                         "integration never act; list it before the integrator");
  }
  if (collider && !law)
    throw InputError(file, key(*collider), "collider " + at(*collider) + " without a contact law: pairs would be found "
                                               "but no contact force act, and grains pass through each other; list a law "
                                               "(`clump2d help` lists them) after it, or drop the collider");
  if (integrators != 1)
    throw InputError(file, "engine", "exactly one integrator (type = \"leapfrog\") must be listed, found " + std::to_string(integrators));
  if (!dt_given && !timestepper)
    throw InputError(file, "scene.dt", "no timestep: give scene.dt (s) or list a critical_timestep engine");
  if (dt_given && timestepper)
    throw InputError(file, "scene.dt", "both scene.dt and a critical_timestep engine set the timestep: keep one");
}

// [cell] (periodic, or the open domain) and [[wall]] (lines, or a box around the grains placed
// so far: call after the grains are read).
void read_cell_and_walls(const toml::table& root, Scene& s, Vec2 assembly_cell, const std::string& file) {
  // Periodic cell.
  if (const toml::table* ct = sub_table(root, "cell", file)) {
    const ParamValues cp = parse_params(*ct, cell_section_specs(), file, "cell.");
    s.cell.periodic = cp.boolean("periodic");
    Vec2 size = cp.has("size") ? cp.vector2("size") : assembly_cell;
    // periodic = false with no size from anywhere is the open domain, as no [cell] at all (a dict
    // scene's "cell": {"periodic": False} read "cell size must be positive").
    const bool open_domain = !s.cell.periodic && !cp.has("size") && !(size.x > 0.0 && size.y > 0.0);
    if (!open_domain) {
      if (!(size.x > 0.0) || !(size.y > 0.0))
        throw InputError(file, "cell.size",
                         "cell size must be positive (give [Lx, Ly] in metres, or an [assembly] that sets it; for an "
                         "open domain without periodic boundaries leave [cell] out or set periodic = false)");
      if (size.x > kMaxCoordinate || size.y > kMaxCoordinate) throw InputError(file, "cell.size", "cell edge beyond 1e6 m");
      s.cell.h = {size.x, 0.0, 0.0, size.y};
      s.cell.h_initial = s.cell.h;
    }
  }

  // Walls.
  if (const toml::array* walls = sub_array(root, "wall", file)) {
    for (std::size_t i = 0; i < walls->size(); ++i) {
      const std::string prefix = "wall[" + std::to_string(i) + "].";
      if (walls->get(i)->as_table()->contains("box")) {  // four walls around the grains (run/wall_box.hpp)
        const ParamValues bp = parse_params(*walls->get(i)->as_table(), wall_box_specs(), file, prefix);
        for (Wall& w : wall_box_around_grains(s, bp.number("box"), file, prefix + "box")) s.walls.push_back(std::move(w));
        continue;
      }
      const ParamValues wp = parse_params(*walls->get(i)->as_table(), wall_section_specs(), file, prefix);
      Wall w;
      w.name = wp.string("name").empty() ? "wall" + std::to_string(i) : wp.string("name");
      w.point = wp.vector2("point");
      if (std::fabs(w.point.x) > kMaxCoordinate || std::fabs(w.point.y) > kMaxCoordinate)
        throw InputError(file, prefix + "point", "coordinate beyond 1e6 m");
      // Where the squared length overflows ([1e200, 1e200]) or underflows ([1e-170, 0]), the
      // normal is scaled by its largest component first; only a zero vector has no direction.
      const Vec2 n = wp.vector2("normal");
      const double big = std::max(std::fabs(n.x), std::fabs(n.y));
      if (!(big > 0.0)) throw InputError(file, prefix + "normal", "wall normal [0, 0] has no direction: give a non-zero vector");
      auto unit = [](Vec2 v) { return (1.0 / norm(v)) * v; };
      auto is_unit = [](Vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::fabs(norm(v) - 1.0) <= 1e-12; };
      w.normal = unit(n);
      if (!is_unit(w.normal)) w.normal = unit(Vec2{n.x / big, n.y / big});
      if (!is_unit(w.normal)) throw InputError(file, prefix + "normal", "wall normal cannot be normalised");
      w.velocity = wp.vector2("velocity");
      s.walls.push_back(w);
    }
  }
}

}  // namespace

LoadedScene read_scene_text(const std::string& text, const std::string& origin,
                            const std::filesystem::path& base_dir) {
  if (text.size() > kMaxSceneBytes)
    throw InputError(origin, "", "scene text of " + std::to_string(text.size()) + " bytes, above the limit of " +
                                     std::to_string(kMaxSceneBytes) + " (core/input_file.hpp)");
  check_toml_key_depth(text, origin);
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& err) {
    std::ostringstream o;
    o << "TOML syntax error at line " << err.source().begin.line << ", column " << err.source().begin.column << ": "
      << err.description();
    throw InputError(origin, "", o.str());
  }
  const std::string& file = origin;
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    static const char* known[] = {"scene", "cell", "wall", "grain", "assembly", "engine"};
    if (std::none_of(std::begin(known), std::end(known), [&](const char* s) { return key == s; }))
      throw InputError(file, key, "unknown section; valid: [scene], [cell], [[wall]], [[grain]], [assembly], [[engine]]");
    (void)v;
  }

  LoadedScene out;
  Scene& s = out.scene;
  s.scene_file = origin;
  s.scene_hash = sha256_hex(text);

  const toml::table* scene_t = sub_table(root, "scene", file);
  if (!scene_t) throw InputError(file, "scene", "missing [scene] section (needs at least `steps`)");
  const ParamValues sp = parse_params(*scene_t, scene_section_specs(), file, "scene.");
  out.settings.name = sp.string("name");
  s.seed = static_cast<std::uint64_t>(sp.integer("seed"));
  s.thickness = sp.number("thickness");
  s.density = sp.number("density");
  if (sp.given("dt")) s.dt = sp.number("dt");
  s.max_steps = sp.integer("steps");
  out.settings.output_interval = sp.integer("output_interval");
  out.settings.checkpoint_interval = sp.integer("checkpoint_interval");
  out.settings.progress_interval = sp.integer("progress_interval");
  out.settings.snapshots = sp.boolean("snapshots");
  out.settings.vtk_interval = sp.integer("vtk_interval");
  out.settings.spatial_grain_order = sp.string("grain_order") == "spatial";
  s.allow_unstable_dt = sp.boolean("allow_unstable_dt");

  // Grains given element by element.
  if (const toml::array* grains = sub_array(root, "grain", file)) {
    for (std::size_t i = 0; i < grains->size(); ++i) {
      const toml::table& gt = *grains->get(i)->as_table();
      const std::string prefix = "grain[" + std::to_string(i) + "].";
      const toml::node* elements = gt.get("elements");
      if (!elements) throw InputError(file, prefix + "elements", "required key is missing ([[x, y, r], ...] in metres)");
      const std::vector<Circle> circles = read_elements(*elements, file, prefix + "elements");
      const ParamValues gp = parse_params(gt, grain_section_specs(), file, prefix, {"elements"});
      const double rho = gp.given("density") ? gp.number("density") : s.density;
      const int g = s.add_grain(circles, rho);
      check_grain_mass(s, g, file, prefix + "elements");
      const Vec2 v = gp.vector2("velocity");
      s.grains.vx[g] = v.x;
      s.grains.vy[g] = v.y;
      s.grains.omega[g] = gp.number("spin");
      s.grains.theta[g] = gp.number("angle");
      const std::string& b = gp.string("blocked");
      std::uint8_t mask = 0;
      if (b.find('x') != std::string::npos) mask |= 1;
      if (b.find('y') != std::string::npos) mask |= 2;
      if (b.find('r') != std::string::npos) mask |= 4;
      s.grains.blocked[g] = mask;
      s.update_element_positions(static_cast<std::size_t>(g));
    }
  }

  // Generated or saved assembly of shaped grains.
  Vec2 assembly_cell{0.0, 0.0};
  if (const toml::table* at = sub_table(root, "assembly", file)) {
    const Assembly a = build_assembly(*at, base_dir, file);
    std::size_t total = s.elements.size();
    for (const PlacedGrain& pg : a.grains) total += a.types[static_cast<std::size_t>(pg.type)].circles.size();
    if (total > kMaxElements)
      throw InputError(file, "assembly", std::to_string(total) + " elements in the scene, above the limit of " +
                                             std::to_string(kMaxElements) + " (core/input_file.hpp)");
    for (const GrainType& t : a.types) s.grain_type_names.push_back(t.name);
    for (const PlacedGrain& pg : a.grains) {
      const GrainType& t = a.types[static_cast<std::size_t>(pg.type)];
      std::vector<Circle> world;
      world.reserve(t.circles.size());
      const double c = std::cos(pg.angle), sn = std::sin(pg.angle);
      for (const Circle& e : t.circles) world.push_back({pg.x + c * e.x - sn * e.y, pg.y + sn * e.x + c * e.y, e.r});
      const int g = s.add_grain(world, s.density, pg.type);
      check_grain_mass(s, g, file, "assembly");
    }
    assembly_cell = {a.cell_x, a.cell_y};
    out.assembly = std::make_shared<Assembly>(a);
  }
  if (s.grains.size() == 0) throw InputError(file, "grain", "the scene has no grains: give [[grain]] entries or an [assembly]");

  read_cell_and_walls(root, s, assembly_cell, file);

  if (sp.string("grain_order") == "spatial") order_grains_spatially(s);  // no engines or pairs yet
  s.update_all_element_positions();
  if (!sp.boolean("allow_initial_overlap")) {
    int ga = -1, gb = -1;
    const double ov = initial_overlap(s, ga, gb);
    if (ov > 1e-9) {
      std::ostringstream o;
      o << "grains " << ga << " and " << gb << " overlap at the start by " << ov
        << " of the smaller element radius (set scene.allow_initial_overlap = true to accept)";
      throw InputError(file, "grain", o.str());
    }
  }

  // Engines, in the listed order.
  const toml::array* engines = sub_array(root, "engine", file);
  if (!engines || engines->empty())
    throw InputError(file, "engine", "the scene lists no engines: add [[engine]] tables (`clump2d help` lists them)");
  for (std::size_t i = 0; i < engines->size(); ++i) {
    const toml::table& et = *engines->get(i)->as_table();
    const std::string prefix = "engine[" + std::to_string(i) + "].";
    const auto type = et["type"].value<std::string>();
    if (!type) throw InputError(file, prefix + "type", "each [[engine]] needs a string `type`");
    const EngineInfo* info = find_engine(*type);
    if (!info) {
      std::string valid;
      for (const auto& row : engine_registry()) valid += (valid.empty() ? "" : ", ") + std::string(row.name);
      throw InputError(file, prefix + "type", "unknown engine '" + *type + "'; valid engines: " + valid);
    }
    ParamValues pv = parse_params(et, info->params(), file, prefix + *type + ".", {"type"});
    out.pipeline.push_back(std::string(info->name) + "(" + pv.describe() + ")");
    try {
      s.engines.push_back(info->create(std::move(pv)));
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& err) {
      throw InputError(file, prefix + *type, err.what());
    }
  }
  check_engine_list(s, file, sp.given("dt"));
  return out;
}

LoadedScene read_scene_file(const std::filesystem::path& path) {
  const std::string text = read_input_file(path, "scene file", kMaxSceneBytes);
  return read_scene_text(text, path.string(), path.parent_path());
}

}  // namespace clump2d
