#include "core/state_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "core/engine.hpp"
#include "core/grain_fields.hpp"
#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "core/scene.hpp"

namespace clump2d {

namespace {
constexpr char kMagic[8] = {'C', 'L', 'U', 'M', 'P', '2', 'D', 'S'};
// 4: engine sections carry their parameters; the collider's and the timestep's state; elastic
// energy and centred kinetic energy; the runner's section. 5: pairs field by field, the laws'
// contact history by name (PairHistoryLayout). 6: the header keeps mechanics only (the initial
// domain; a protocol's stage, friction override and strain reference are in its own section), and
// the checksum is FNV-1a with its published offset basis (5 had one digit short). Older files are
// refused, by their version before their checksum so that the message says why. 7: the circular
// specimen's cascade servo (its outer correction and time constant).
constexpr std::uint64_t kVersion = 7;

// FNV-1a, 64 bit.
std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 1099511628211ull;
  }
  return h;
}
}  // namespace

std::uint64_t state_format_version() { return kVersion; }

namespace {

void write_mat(StateWriter& w, const Mat2& m) {
  w.f64(m.xx);
  w.f64(m.xy);
  w.f64(m.yx);
  w.f64(m.yy);
}
Mat2 read_mat(StateReader& r) {
  Mat2 m;
  m.xx = r.f64();
  m.xy = r.f64();
  m.yx = r.f64();
  m.yy = r.f64();
  return m;
}

// The field checks of a loaded state: a file whose checksum is right can still hold nonsense
// (written by another tool, or edited); nothing that would index out of range or feed NaN into
// the step gets through.
class StateCheck {
 public:
  explicit StateCheck(std::string origin) : origin_(std::move(origin)) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(origin_, "", "state file field " + what);
  }
  void finite(const std::vector<double>& v, const char* name) const { require_finite(v, name, origin_); }
  void positive(const std::vector<double>& v, const char* name) const {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!(v[i] > 0.0) || !std::isfinite(v[i])) fail(std::string(name) + "[" + std::to_string(i) + "] is not a positive number");
  }
  void non_negative(const std::vector<double>& v, const char* name) const {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!(v[i] >= 0.0) || !std::isfinite(v[i])) fail(std::string(name) + "[" + std::to_string(i) + "] is negative or not finite");
  }
  void size(std::size_t got, std::size_t want, const char* name) const {
    if (got != want) fail(std::string(name) + " has " + std::to_string(got) + " entries, expected " + std::to_string(want));
  }
  void finite(double v, const char* name) const { require_finite(v, name, origin_); }

 private:
  std::string origin_;
};

std::string state_name(const GrainField& f) { return std::string("grains.") + f.name; }

void check_values(const StateCheck& c, const GrainField& f, const GrainArrays& g) {
  const auto* v = std::get_if<std::vector<double> GrainArrays::*>(&f.member);
  if (!v) throw std::logic_error(state_name(f) + ": value checks are for real fields");
  const std::string name = state_name(f);
  if (f.check == GrainCheck::finite) c.finite(g.**v, name.c_str());
  if (f.check == GrainCheck::positive) c.positive(g.**v, name.c_str());
  if (f.check == GrainCheck::non_negative) c.non_negative(g.**v, name.c_str());
}

void write_values(StateWriter& w, const std::vector<double>& v) { w.f64s(v); }
void write_values(StateWriter& w, const std::vector<std::uint8_t>& v) { w.u8s(v); }
void write_values(StateWriter& w, const std::vector<int>& v) { w.i32s(v); }
void read_values(StateReader& r, std::vector<double>& v) { v = r.f64s(); }
void read_values(StateReader& r, std::vector<std::uint8_t>& v) { v = r.u8s(); }
void read_values(StateReader& r, std::vector<int>& v) { v = r.i32s(); }

void check_mechanics(const StateCheck& c, const GrainArrays& g, const ElementArrays& el, const std::vector<Wall>& walls,
                     const Cell& cell, const std::vector<ElementPair>& pairs, const std::vector<WallPair>& wall_pairs) {
  const std::size_t n = g.x.size(), m = el.grain.size();
  // The grain fields the file carries (core/grain_fields.hpp): one value per grain each, then what
  // each field's values must be, check by check in the table's order.
  for (const GrainField& f : grain_fields())
    if (f.outputs & kGrainState) c.size(visit_field(f, g, [](const auto& v) { return v.size(); }), n, state_name(f).c_str());
  for (GrainCheck check : {GrainCheck::finite, GrainCheck::positive, GrainCheck::non_negative})
    for (const GrainField& f : grain_fields())
      if ((f.outputs & kGrainState) && f.check == check) check_values(c, f, g);
  c.size(el.ox.size(), m, "elements.ox");
  c.size(el.oy.size(), m, "elements.oy");
  c.size(el.radius.size(), m, "elements.radius");
  c.finite(el.ox, "elements.ox");
  c.finite(el.oy, "elements.oy");
  c.positive(el.radius, "elements.radius");
  // Elements of grain i are the contiguous range [first_element[i], + element_count[i]), in grain order.
  std::size_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (g.first_element[i] < 0 || static_cast<std::size_t>(g.first_element[i]) != next || g.element_count[i] < 1)
      c.fail("grains.first_element/element_count of grain " + std::to_string(i) + " do not tile the element list");
    next += static_cast<std::size_t>(g.element_count[i]);
    if (next > m) c.fail("grains.element_count of grain " + std::to_string(i) + " runs past the " + std::to_string(m) + " elements");
    for (int e = g.first_element[i]; e < g.first_element[i] + g.element_count[i]; ++e)
      if (el.grain[static_cast<std::size_t>(e)] != static_cast<int>(i))
        c.fail("elements.grain[" + std::to_string(e) + "] is not its range's grain " + std::to_string(i));
  }
  if (next != m) c.fail("the grains' element ranges cover " + std::to_string(next) + " of " + std::to_string(m) + " elements");
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    for (double v : {wall.point.x, wall.point.y, wall.normal.x, wall.normal.y, wall.velocity.x, wall.velocity.y})
      c.finite(v, ("walls[" + std::to_string(w) + "]").c_str());
    if (std::fabs(std::hypot(wall.normal.x, wall.normal.y) - 1.0) > 1e-9) c.fail("walls[" + std::to_string(w) + "].normal is not a unit vector");
  }
  for (const Mat2* h : {&cell.h, &cell.h_initial, &cell.velocity_gradient})
    for (double v : {h->xx, h->xy, h->yx, h->yy}) c.finite(v, "cell");
  if (cell.periodic && !(cell.h.det() > 0.0)) c.fail("cell.h of the periodic cell has no positive area");
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const ElementPair& p = pairs[k];
    if (p.a < 0 || p.b < 0 || static_cast<std::size_t>(p.b) >= m || p.a >= p.b ||
        el.grain[static_cast<std::size_t>(p.a)] == el.grain[static_cast<std::size_t>(p.b)])
      c.fail("pairs[" + std::to_string(k) + "] joins elements (" + std::to_string(p.a) + ", " + std::to_string(p.b) +
             ") that are not a < b of two grains");
    for (double v : {p.normal_force, p.shear_force}) c.finite(v, ("pairs[" + std::to_string(k) + "]").c_str());
  }
  for (std::size_t k = 0; k < wall_pairs.size(); ++k) {
    const WallPair& p = wall_pairs[k];
    if (p.element < 0 || static_cast<std::size_t>(p.element) >= m || p.wall < 0 || static_cast<std::size_t>(p.wall) >= walls.size())
      c.fail("wall_pairs[" + std::to_string(k) + "] refers to a missing element or wall");
    for (double v : {p.normal_force, p.shear_force}) c.finite(v, ("wall_pairs[" + std::to_string(k) + "]").c_str());
  }
}

// The pair lists field by field, then every history slot by name (its element-pair column, its
// wall-pair column).
void write_pairs(StateWriter& w, const Scene& s) {
  const std::size_t n = s.pairs.size(), nw = s.wall_pairs.size(), stride = s.history_layout.stride();
  std::vector<int> a(n), b(n), ix(n), iy(n), touch(n);
  std::vector<double> fn(n), fs(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ElementPair& p = s.pairs[i];
    a[i] = p.a, b[i] = p.b, ix[i] = p.image_x, iy[i] = p.image_y, touch[i] = static_cast<int>(p.touching);
    fn[i] = p.normal_force, fs[i] = p.shear_force;
  }
  for (const auto* v : {&a, &b, &ix, &iy, &touch}) w.i32s(*v);
  w.f64s(fn);
  w.f64s(fs);
  std::vector<int> we(nw), ww(nw), wt(nw);
  std::vector<double> wfn(nw), wfs(nw);
  for (std::size_t i = 0; i < nw; ++i) {
    const WallPair& p = s.wall_pairs[i];
    we[i] = p.element, ww[i] = p.wall, wt[i] = static_cast<int>(p.touching), wfn[i] = p.normal_force, wfs[i] = p.shear_force;
  }
  for (const auto* v : {&we, &ww, &wt}) w.i32s(*v);
  w.f64s(wfn);
  w.f64s(wfs);
  w.u64(stride);
  for (std::size_t k = 0; k < stride; ++k) {
    w.str(s.history_layout.slots[k].name);
    std::vector<double> col(n), wcol(nw);
    for (std::size_t i = 0; i < n; ++i) col[i] = s.pair_history[i * stride + k];
    for (std::size_t i = 0; i < nw; ++i) wcol[i] = s.wall_pair_history[i * stride + k];
    w.f64s(col);
    w.f64s(wcol);
  }
}

struct LoadedPairs {
  std::vector<ElementPair> pairs;
  std::vector<WallPair> wall_pairs;
  std::vector<std::string> names;                   // history slots in the file
  std::vector<std::vector<double>> columns, wall_columns;
};

LoadedPairs read_pairs(StateReader& r, const StateCheck& check) {
  LoadedPairs out;
  std::vector<int> a = r.i32s(), b = r.i32s(), ix = r.i32s(), iy = r.i32s(), touch = r.i32s();
  std::vector<double> fn = r.f64s(), fs = r.f64s();
  const std::size_t n = a.size();
  for (const auto* v : {&b, &ix, &iy, &touch}) check.size(v->size(), n, "pairs");
  check.size(fn.size(), n, "pairs.normal_force");
  check.size(fs.size(), n, "pairs.shear_force");
  out.pairs.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (ix[i] < -32768 || ix[i] > 32767 || iy[i] < -32768 || iy[i] > 32767) check.fail("pairs image out of range");
    out.pairs[i] = ElementPair{a[i], b[i], static_cast<std::int16_t>(ix[i]), static_cast<std::int16_t>(iy[i]),
                               static_cast<std::uint32_t>(touch[i] != 0), fn[i], fs[i]};
  }
  std::vector<int> we = r.i32s(), ww = r.i32s(), wt = r.i32s();
  std::vector<double> wfn = r.f64s(), wfs = r.f64s();
  const std::size_t nw = we.size();
  for (const auto* v : {&ww, &wt}) check.size(v->size(), nw, "wall_pairs");
  check.size(wfn.size(), nw, "wall_pairs.normal_force");
  check.size(wfs.size(), nw, "wall_pairs.shear_force");
  out.wall_pairs.resize(nw);
  for (std::size_t i = 0; i < nw; ++i)
    out.wall_pairs[i] = WallPair{we[i], ww[i], static_cast<std::uint32_t>(wt[i] != 0), 0, wfn[i], wfs[i]};
  const std::uint64_t slots = r.u64();
  if (slots > 1000) check.fail("history: " + std::to_string(slots) + " slots");
  for (std::uint64_t k = 0; k < slots; ++k) {
    out.names.push_back(r.str());
    out.columns.push_back(r.f64s());
    out.wall_columns.push_back(r.f64s());
    check.size(out.columns.back().size(), n, ("history " + out.names.back()).c_str());
    check.size(out.wall_columns.back().size(), nw, ("history " + out.names.back()).c_str());
    check.finite(out.columns.back(), ("history " + out.names.back()).c_str());
    check.finite(out.wall_columns.back(), ("history " + out.names.back()).c_str());
  }
  return out;
}

// The file's history columns into the scene's rows by name. resume: every slot of either side must
// be in the other (the same scene file); otherwise slots the file lacks start at zero and the
// file's others are dropped, both listed in the report.
void apply_history(Scene& s, const LoadedPairs& lp, StateUse use, StateLoadReport& report, const std::string& origin) {
  const std::size_t n = s.pairs.size(), nw = s.wall_pairs.size(), stride = s.history_layout.stride();
  s.pair_history.assign(n * stride, 0.0);
  s.wall_pair_history.assign(nw * stride, 0.0);
  for (std::size_t k = 0; k < stride; ++k) {
    const std::string& name = s.history_layout.slots[k].name;
    const auto it = std::find(lp.names.begin(), lp.names.end(), name);
    if (it == lp.names.end()) {
      if (use == StateUse::resume) throw InputError(origin, "", "checkpoint has no contact history '" + name + "'");
      report.history_zeroed.push_back(name);
      continue;
    }
    const std::size_t c = static_cast<std::size_t>(it - lp.names.begin());
    for (std::size_t i = 0; i < n; ++i) s.pair_history[i * stride + k] = lp.columns[c][i];
    for (std::size_t i = 0; i < nw; ++i) s.wall_pair_history[i * stride + k] = lp.wall_columns[c][i];
  }
  for (const std::string& name : lp.names)
    if (s.history_layout.find(name) < 0) {
      if (use == StateUse::resume)
        throw InputError(origin, "", "checkpoint holds contact history '" + name + "' that no listed engine keeps");
      report.history_dropped.push_back(name);
    }
}

}  // namespace

void save_state_file(const Scene& s, const std::filesystem::path& path, const std::string& runner) {
  StateWriter w;
  w.bytes(kMagic, sizeof kMagic);
  w.u64(kVersion);
  w.str(s.scene_hash);
  w.f64(s.time);
  w.i64(s.step);
  w.f64(s.dt);
  w.f64(s.initial_domain.x);
  w.f64(s.initial_domain.y);
  const EnergyLedger& e = s.energy;
  for (double v : {e.boundary_work, e.gravity_work, e.friction_dissipation, e.viscous_dissipation,
                   e.local_damping_dissipation, e.dashpot_dissipation, e.initial})
    w.f64(v);
  w.f64(s.elastic_energy);
  w.f64(s.kinetic_centred);
  w.u64(s.cell.periodic ? 1 : 0);
  write_mat(w, s.cell.h);
  write_mat(w, s.cell.h_initial);
  write_mat(w, s.cell.velocity_gradient);
  const GrainArrays& g = s.grains;
  for (const GrainField& f : grain_fields())
    if (f.outputs & kGrainState) visit_field(f, g, [&w](const auto& v) { write_values(w, v); });
  const ElementArrays& el = s.elements;
  w.i32s(el.grain);
  w.f64s(el.ox);
  w.f64s(el.oy);
  w.f64s(el.radius);
  w.u64(s.walls.size());
  for (const Wall& wall : s.walls) {
    w.str(wall.name);
    for (double v : {wall.point.x, wall.point.y, wall.normal.x, wall.normal.y, wall.velocity.x, wall.velocity.y})
      w.f64(v);
  }
  write_pairs(w, s);
  w.u64(s.engines.size());
  for (const auto& eng : s.engines) {
    w.str(eng->type());
    w.str(eng->params().fingerprint());
    StateWriter sub;
    eng->save_state(sub);
    w.str(sub.buffer());
  }
  w.str(runner);
  const std::uint64_t sum = fnv1a(w.buffer().data(), w.buffer().size());
  w.u64(sum);
  write_file_atomic(path, w.buffer());
}

StateLoadReport load_state_file(Scene& s, const std::filesystem::path& path, StateUse use) {
  const std::string origin = path.string();
  std::string data = read_input_file(path, "state file", kMaxStateBytes);
  if (data.size() < sizeof kMagic + 16 || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(origin, "", "not a clump2d state file");
  StateLoadReport report;
  std::memcpy(&report.version, data.data() + sizeof kMagic, 8);
  if (report.version != kVersion)
    throw InputError(origin, "", "state file format version " + std::to_string(report.version) + ", this clump2d reads version " +
                                     std::to_string(kVersion) + " only (re-run the run that wrote it with this build)");
  std::uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - 8, 8);
  if (fnv1a(data.data(), data.size() - 8) != stored) throw InputError(origin, "", "state file checksum mismatch (truncated or corrupt)");
  data.resize(data.size() - 8);
  StateReader r(std::move(data), origin);
  char magic[8];
  r.bytes(magic, 8);
  r.u64();  // the version, checked above
  const std::string hash = r.str();
  if (use == StateUse::resume && hash != s.scene_hash)
    throw InputError(origin, "", "checkpoint was written by a different scene file (hash mismatch); use --from to start a new scene from a state");
  const StateCheck check(origin);
  const double time = r.f64();
  const std::int64_t step = r.i64();
  const double dt = r.f64();
  Vec2 initial_domain;
  initial_domain.x = r.f64();
  initial_domain.y = r.f64();
  EnergyLedger e;
  e.boundary_work = r.f64();
  e.gravity_work = r.f64();
  e.friction_dissipation = r.f64();
  e.viscous_dissipation = r.f64();
  e.local_damping_dissipation = r.f64();
  e.dashpot_dissipation = r.f64();
  e.initial = r.f64();
  const double elastic = r.f64();
  const double kinetic_centred = r.f64();
  check.finite(time, "time");
  if (step < 0) check.fail("step is negative");
  if (!(dt >= 0.0) || !std::isfinite(dt)) check.fail("dt is negative or not finite");
  for (double v : {initial_domain.x, initial_domain.y, e.boundary_work, e.gravity_work, e.friction_dissipation,
                   e.viscous_dissipation, e.local_damping_dissipation, e.dashpot_dissipation, e.initial, elastic,
                   kinetic_centred})
    check.finite(v, "energy/initial domain");
  Cell cell;
  cell.periodic = r.u64() != 0;
  cell.h = read_mat(r);
  cell.h_initial = read_mat(r);
  cell.velocity_gradient = read_mat(r);
  GrainArrays g;
  for (const GrainField& f : grain_fields())
    if (f.outputs & kGrainState) visit_field(f, g, [&r](auto& v) { read_values(r, v); });
  for (const GrainField& f : grain_fields())  // the rest (forces) start at 0
    if (!(f.outputs & kGrainState)) visit_field(f, g, [n = g.x.size()](auto& v) { v.assign(n, {}); });
  ElementArrays el;
  el.grain = r.i32s();
  el.ox = r.f64s();
  el.oy = r.f64s();
  el.radius = r.f64s();
  el.wx.assign(el.grain.size(), 0.0);
  el.wy.assign(el.grain.size(), 0.0);
  const std::uint64_t nwalls = r.u64();
  if (nwalls > 1000000) check.fail("walls: " + std::to_string(nwalls) + " walls");
  std::vector<Wall> walls(nwalls);
  for (Wall& wall : walls) {
    wall.name = r.str();
    wall.point.x = r.f64();
    wall.point.y = r.f64();
    wall.normal.x = r.f64();
    wall.normal.y = r.f64();
    wall.velocity.x = r.f64();
    wall.velocity.y = r.f64();
  }
  LoadedPairs lp = read_pairs(r, check);
  check_mechanics(check, g, el, walls, cell, lp.pairs, lp.wall_pairs);
  struct Section {
    std::string type, params, state;
  };
  const std::uint64_t nengines = r.u64();
  if (nengines > 10000) check.fail("engines: " + std::to_string(nengines) + " engines");
  std::vector<Section> sections(nengines);
  for (Section& sec : sections) {
    sec.type = r.str();
    sec.params = r.str();
    sec.state = r.str();
  }
  report.runner = r.str();

  if (use == StateUse::resume) {
    if (sections.size() != s.engines.size()) throw InputError(origin, "", "checkpoint engine list does not match the scene");
    for (std::size_t i = 0; i < sections.size(); ++i)
      if (sections[i].type != s.engines[i]->type())
        throw InputError(origin, "", "checkpoint engine '" + sections[i].type + "' does not match '" + s.engines[i]->type() + "'");
  }

  s.grains = std::move(g);
  s.elements = std::move(el);
  s.walls = std::move(walls);
  s.cell = cell;
  s.pairs = std::move(lp.pairs);
  s.pairs_changed();
  s.wall_pairs = std::move(lp.wall_pairs);
  s.ensure_history_layout();
  apply_history(s, lp, use, report, origin);
  s.update_all_element_positions();
  if (use == StateUse::mechanics) {
    // A new scene starts its clock, strains and energy ledger from the loaded configuration.
    s.cell.h_initial = s.cell.h;
    s.initial_domain = {};
    return report;
  }
  s.time = time;
  s.step = step;
  if (use == StateUse::resume) {
    s.dt = dt;
    s.initial_domain = initial_domain;
    s.energy = e;
    s.elastic_energy = elastic;
    s.kinetic_centred = kinetic_centred;
    s.pairs_valid = true;
    for (std::size_t i = 0; i < sections.size(); ++i) {
      StateReader sub(sections[i].state, origin);
      s.engines[i]->load_state(sub);
      report.restored.push_back(s.engines[i]->type());
    }
    return report;
  }
  // continue_run: the configuration and its clock; strains and the ledger start again here
  // (elastic energy stored in the loaded contacts counts as initial).
  s.cell.h_initial = s.cell.h;
  s.initial_domain = {};
  s.elastic_energy = elastic;
  for (std::size_t i = 0; i < s.engines.size(); ++i) {
    Engine& eng = *s.engines[i];
    const bool same = i < sections.size() && sections[i].type == eng.type() && sections[i].params == eng.params().fingerprint();
    if (eng.continues_from_state() && same) {
      StateReader sub(sections[i].state, origin);
      eng.load_state(sub);
      report.restored.push_back(eng.type());
    } else {
      report.fresh.push_back(eng.type());
    }
  }
  if (std::find(report.restored.begin(), report.restored.end(), "verlet_collider") != report.restored.end())
    s.pairs_valid = true;
  return report;
}

}  // namespace clump2d
