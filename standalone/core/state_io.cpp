#include "core/state_io.hpp"

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "core/engine.hpp"
#include "core/input_error.hpp"
#include "core/scene.hpp"

namespace clump2d {

namespace {
constexpr char kMagic[8] = {'C', 'L', 'U', 'M', 'P', '2', 'D', 'S'};
constexpr std::uint64_t kVersion = 3;  // 2: ElementPair gained normal_x, normal_y; 3: friction_override

std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 1099511628211ull;
  }
  return h;
}
}  // namespace

void StateWriter::bytes(const void* data, std::size_t n) { buf_.append(static_cast<const char*>(data), n); }
void StateWriter::u64(std::uint64_t v) { bytes(&v, sizeof v); }
void StateWriter::f64(double v) { bytes(&v, sizeof v); }
void StateWriter::str(const std::string& s) {
  u64(s.size());
  bytes(s.data(), s.size());
}
void StateWriter::f64s(const std::vector<double>& v) {
  u64(v.size());
  bytes(v.data(), v.size() * sizeof(double));
}
void StateWriter::i32s(const std::vector<int>& v) {
  u64(v.size());
  bytes(v.data(), v.size() * sizeof(int));
}
void StateWriter::u8s(const std::vector<std::uint8_t>& v) {
  u64(v.size());
  bytes(v.data(), v.size());
}

void StateReader::bytes(void* data, std::size_t n) {
  if (pos_ + n > buf_.size()) throw InputError(origin_, "", "state file is truncated or corrupt");
  std::memcpy(data, buf_.data() + pos_, n);
  pos_ += n;
}
std::uint64_t StateReader::u64() {
  std::uint64_t v;
  bytes(&v, sizeof v);
  return v;
}
double StateReader::f64() {
  double v;
  bytes(&v, sizeof v);
  return v;
}
std::string StateReader::str() {
  const std::uint64_t n = u64();
  if (n > buf_.size()) throw InputError(origin_, "", "state file is corrupt (string length)");
  std::string s(n, '\0');
  bytes(s.data(), n);
  return s;
}
std::vector<double> StateReader::f64s() {
  const std::uint64_t n = u64();
  if (n > buf_.size()) throw InputError(origin_, "", "state file is corrupt (array length)");
  std::vector<double> v(n);
  bytes(v.data(), n * sizeof(double));
  return v;
}
std::vector<int> StateReader::i32s() {
  const std::uint64_t n = u64();
  if (n > buf_.size()) throw InputError(origin_, "", "state file is corrupt (array length)");
  std::vector<int> v(n);
  bytes(v.data(), n * sizeof(int));
  return v;
}
std::vector<std::uint8_t> StateReader::u8s() {
  const std::uint64_t n = u64();
  if (n > buf_.size()) throw InputError(origin_, "", "state file is corrupt (array length)");
  std::vector<std::uint8_t> v(n);
  bytes(v.data(), n);
  return v;
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());  // as the shapes callers expect
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) throw std::runtime_error("write failed for " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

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

}  // namespace

void save_state_file(const Scene& s, const std::filesystem::path& path) {
  StateWriter w;
  w.bytes(kMagic, sizeof kMagic);
  w.u64(kVersion);
  w.str(s.scene_hash);
  w.f64(s.time);
  w.i64(s.step);
  w.f64(s.dt);
  w.str(s.stage);
  w.i64(s.stage_index);
  w.f64(s.friction_override);
  w.f64(s.strain_reference.x);
  w.f64(s.strain_reference.y);
  const EnergyLedger& e = s.energy;
  for (double v : {e.boundary_work, e.gravity_work, e.friction_dissipation, e.viscous_dissipation,
                   e.local_damping_dissipation, e.dashpot_dissipation, e.initial})
    w.f64(v);
  w.u64(s.cell.periodic ? 1 : 0);
  write_mat(w, s.cell.h);
  write_mat(w, s.cell.h_initial);
  write_mat(w, s.cell.velocity_gradient);
  const GrainArrays& g = s.grains;
  for (const auto* v : {&g.x, &g.y, &g.theta, &g.vx, &g.vy, &g.omega, &g.mass, &g.inertia, &g.inv_mass,
                        &g.inv_inertia, &g.area})
    w.f64s(*v);
  w.u8s(g.blocked);
  w.i32s(g.first_element);
  w.i32s(g.element_count);
  w.i32s(g.type);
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
  w.u64(s.pairs.size());
  w.bytes(s.pairs.data(), s.pairs.size() * sizeof(ElementPair));
  w.u64(s.wall_pairs.size());
  w.bytes(s.wall_pairs.data(), s.wall_pairs.size() * sizeof(WallPair));
  w.u64(s.engines.size());
  for (const auto& eng : s.engines) {
    w.str(eng->type());
    StateWriter sub;
    eng->save_state(sub);
    w.str(sub.buffer());
  }
  const std::uint64_t sum = fnv1a(w.buffer().data(), w.buffer().size());
  w.u64(sum);
  write_file_atomic(path, w.buffer());
}

void load_state_file(Scene& s, const std::filesystem::path& path, bool with_engines) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot open state file");
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string data = ss.str();
  const std::string origin = path.string();
  if (data.size() < sizeof kMagic + 16 || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(origin, "", "not a clump2d state file");
  std::uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - 8, 8);
  if (fnv1a(data.data(), data.size() - 8) != stored) throw InputError(origin, "", "state file checksum mismatch (truncated or corrupt)");
  data.resize(data.size() - 8);
  StateReader r(std::move(data), origin);
  char magic[8];
  r.bytes(magic, 8);
  const std::uint64_t version = r.u64();
  if (version != kVersion && version != 2) throw InputError(origin, "", "unsupported state file version");
  const std::string hash = r.str();
  if (with_engines && hash != s.scene_hash)
    throw InputError(origin, "", "checkpoint was written by a different scene file (hash mismatch); use --from to start a new scene from a state");
  const double time = r.f64();
  const std::int64_t step = r.i64();
  const double dt = r.f64();
  std::string stage = r.str();
  const std::int64_t stage_index = r.i64();
  // The stage's friction must be in force for the first step after a resume: the laws run before
  // the protocol that sets it each step (version 2 files have none: the laws' own mu).
  const double friction_override = version >= 3 ? r.f64() : -1.0;
  Vec2 ref;
  ref.x = r.f64();
  ref.y = r.f64();
  EnergyLedger e;
  e.boundary_work = r.f64();
  e.gravity_work = r.f64();
  e.friction_dissipation = r.f64();
  e.viscous_dissipation = r.f64();
  e.local_damping_dissipation = r.f64();
  e.dashpot_dissipation = r.f64();
  e.initial = r.f64();
  Cell cell;
  cell.periodic = r.u64() != 0;
  cell.h = read_mat(r);
  cell.h_initial = read_mat(r);
  cell.velocity_gradient = read_mat(r);
  GrainArrays g;
  for (auto* v : {&g.x, &g.y, &g.theta, &g.vx, &g.vy, &g.omega, &g.mass, &g.inertia, &g.inv_mass, &g.inv_inertia,
                  &g.area})
    *v = r.f64s();
  g.blocked = r.u8s();
  g.first_element = r.i32s();
  g.element_count = r.i32s();
  g.type = r.i32s();
  g.fx.assign(g.x.size(), 0.0);
  g.fy.assign(g.x.size(), 0.0);
  g.torque.assign(g.x.size(), 0.0);
  ElementArrays el;
  el.grain = r.i32s();
  el.ox = r.f64s();
  el.oy = r.f64s();
  el.radius = r.f64s();
  el.wx.assign(el.grain.size(), 0.0);
  el.wy.assign(el.grain.size(), 0.0);
  std::vector<Wall> walls(r.u64());
  for (Wall& wall : walls) {
    wall.name = r.str();
    wall.point.x = r.f64();
    wall.point.y = r.f64();
    wall.normal.x = r.f64();
    wall.normal.y = r.f64();
    wall.velocity.x = r.f64();
    wall.velocity.y = r.f64();
  }
  std::vector<ElementPair> pairs(r.u64());
  r.bytes(pairs.data(), pairs.size() * sizeof(ElementPair));
  std::vector<WallPair> wall_pairs(r.u64());
  r.bytes(wall_pairs.data(), wall_pairs.size() * sizeof(WallPair));

  s.grains = std::move(g);
  s.elements = std::move(el);
  s.walls = std::move(walls);
  s.cell = cell;
  s.pairs = std::move(pairs);
  s.pairs_changed();
  s.wall_pairs = std::move(wall_pairs);
  s.update_all_element_positions();
  if (with_engines) {
    s.time = time;
    s.step = step;
    s.dt = dt;
    s.stage = stage;
    s.stage_index = static_cast<int>(stage_index);
    s.friction_override = friction_override;
    s.strain_reference = ref;
    s.energy = e;
    const std::uint64_t n = r.u64();
    if (n != s.engines.size()) throw InputError(origin, "", "checkpoint engine list does not match the scene");
    for (auto& eng : s.engines) {
      const std::string type = r.str();
      if (type != eng->type()) throw InputError(origin, "", "checkpoint engine '" + type + "' does not match '" + eng->type() + "'");
      StateReader sub(r.str(), origin);
      eng->load_state(sub);
    }
  } else {
    // A new scene starts its clock, strains and energy ledger from the loaded configuration.
    s.cell.h_initial = s.cell.h;
    s.strain_reference = {};
  }
}

}  // namespace clump2d
