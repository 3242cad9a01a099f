#include "run/vtk_frames.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <stdexcept>
#include <type_traits>

#include "core/grain_fields.hpp"
#include "core/input_error.hpp"
#include "core/state_io.hpp"
#include "run/contact_network.hpp"

namespace fs = std::filesystem;

namespace clump2d {

namespace {

const char* const kDatasets[4] = {"elements", "grains", "contacts", "boundary"};

Vec2 reduced(const Scene& s, const Mat2& hinv, std::size_t g) {
  return s.cell.periodic ? hinv * Vec2{s.grains.x[g], s.grains.y[g]} : Vec2{0.0, 0.0};
}

Vec2 unwrapped(const Scene& s, std::size_t g, double kx, double ky) {
  const Mat2& h = s.cell.h;
  const Vec2 x{s.grains.x[g], s.grains.y[g]};
  if (!s.cell.periodic) return x;
  return x + Vec2{h.xx * kx + h.xy * ky, h.yx * kx + h.yy * ky};
}

}  // namespace

GrainDisplacement::Positions GrainDisplacement::positions(const Scene& s) {
  Positions p;
  p.step = s.step;
  p.x = s.grains.x;
  p.y = s.grains.y;
  p.sx.resize(s.grains.size());
  p.sy.resize(s.grains.size());
  const Mat2 hinv = s.cell.periodic ? s.cell.h.inverse() : Mat2::identity();
  for (std::size_t g = 0; g < s.grains.size(); ++g) {
    const Vec2 r = reduced(s, hinv, g);
    p.sx[g] = r.x;
    p.sy[g] = r.y;
  }
  return p;
}

void GrainDisplacement::reset(const Scene& s) {
  strain_reference_ = strain_reference(s);
  reference_ = last_ = marked_ = positions(s);
  wraps_x_.assign(s.grains.size(), 0);
  wraps_y_.assign(s.grains.size(), 0);
}

void GrainDisplacement::mark(const Scene& s) { marked_ = positions(s); }

void GrainDisplacement::count_wraps(const Scene& s) {
  if (!s.cell.periodic) return;
  // In place (every 100 steps: no allocation); last_ keeps the positions of the sample too, as
  // the checkpoint saves them.
  const Mat2 hinv = s.cell.h.inverse();
  for (std::size_t g = 0; g < s.grains.size(); ++g) {
    const Vec2 r = reduced(s, hinv, g);
    // A wrap by the collider moves the reduced coordinate by -1 (or +1); the grain's own motion
    // between samples is a small fraction of the cell.
    wraps_x_[g] += static_cast<std::int64_t>(std::lround(last_.sx[g] - r.x));
    wraps_y_[g] += static_cast<std::int64_t>(std::lround(last_.sy[g] - r.y));
    last_.sx[g] = r.x;
    last_.sy[g] = r.y;
  }
  last_.step = s.step;
  std::copy(s.grains.x.begin(), s.grains.x.end(), last_.x.begin());
  std::copy(s.grains.y.begin(), s.grains.y.end(), last_.y.begin());
}

void GrainDisplacement::sample(const Scene& s) {
  if (reference_.x.size() != s.grains.size()) {
    reset(s);
    return;
  }
  if (reference_changed(s)) {
    if (marked_.step != s.step - 1 || marked_.x.size() != s.grains.size()) {
      reset(s);
      return;
    }
    // The reference is the marked state (the step before); the wraps since then count from it.
    strain_reference_ = strain_reference(s);
    reference_ = last_ = marked_;
    wraps_x_.assign(s.grains.size(), 0);
    wraps_y_.assign(s.grains.size(), 0);
  }
  count_wraps(s);
}

std::vector<Vec2> GrainDisplacement::displacements(const Scene& s) const {
  std::vector<Vec2> d(s.grains.size());
  if (reference_.x.size() != d.size()) return d;
  for (std::size_t g = 0; g < d.size(); ++g)
    d[g] = unwrapped(s, g, static_cast<double>(wraps_x_[g]), static_cast<double>(wraps_y_[g])) -
           Vec2{reference_.x[g], reference_.y[g]};
  return d;
}

void GrainDisplacement::save(StateWriter& w) const {
  w.f64(strain_reference_.x);
  w.f64(strain_reference_.y);
  for (const Positions* p : {&reference_, &last_, &marked_}) {
    w.i64(p->step);
    w.f64s(p->x);
    w.f64s(p->y);
    w.f64s(p->sx);
    w.f64s(p->sy);
  }
  w.f64s(std::vector<double>(wraps_x_.begin(), wraps_x_.end()));
  w.f64s(std::vector<double>(wraps_y_.begin(), wraps_y_.end()));
}

void GrainDisplacement::load(StateReader& r, const Scene& s) {
  const std::size_t n = s.grains.size();
  bool ok = true;
  strain_reference_.x = r.finite_f64("grain_displacement.strain_reference.x");
  strain_reference_.y = r.finite_f64("grain_displacement.strain_reference.y");
  for (Positions* p : {&reference_, &last_, &marked_}) {
    p->step = r.i64();
    p->x = r.finite_f64s("grain_displacement.x");
    p->y = r.finite_f64s("grain_displacement.y");
    p->sx = r.finite_f64s("grain_displacement.sx");
    p->sy = r.finite_f64s("grain_displacement.sy");
    ok = ok && p->x.size() == n && p->y.size() == n && p->sx.size() == n && p->sy.size() == n;
  }
  // Whole cell crossings, stored as doubles: a cast of NaN, inf or beyond 2^53 to int64 is undefined.
  const std::vector<double> kx = r.finite_f64s("grain_displacement.wraps_x"), ky = r.finite_f64s("grain_displacement.wraps_y");
  for (const std::vector<double>* k : {&kx, &ky})
    for (double v : *k)
      if (std::fabs(v) > 9007199254740992.0)
        throw InputError(r.origin(), "", "state file field grain_displacement.wraps is beyond 2^53 crossings");
  if (!ok || kx.size() != n || ky.size() != n)
    throw InputError(r.origin(), "", "checkpoint's grain displacement section does not match the grains");
  wraps_x_.resize(n);
  wraps_y_.resize(n);
  for (std::size_t g = 0; g < n; ++g) {
    wraps_x_[g] = static_cast<std::int64_t>(kx[g]);
    wraps_y_[g] = static_cast<std::int64_t>(ky[g]);
  }
}

PolyData elements_dataset(const Scene& s) {
  const auto& el = s.elements;
  PolyData d(PolyData::Cells::vertices);
  d.time_value(s.time);
  std::vector<std::int32_t> grain(el.size());
  for (std::size_t e = 0; e < el.size(); ++e) {
    d.add_point({el.wx[e], el.wy[e]});
    grain[e] = el.grain[e];
  }
  d.point_scalars("radius", el.radius);
  d.point_ints("grain", grain);
  return d;
}

namespace {

// One point-data array of the grains frame: a field of the table (core/grain_fields.hpp) or one
// derived here, at its rank.
void add_grain_field(PolyData& d, const GrainField& f, std::span<const GrainField> all, const GrainArrays& gr) {
  if (f.vtk.part == GrainVtk::Part::vector_y) return;  // written with its x component
  if (f.vtk.part == GrainVtk::Part::vector_x) {
    const GrainField& fy = *(&f + 1);
    if (&fy == all.data() + all.size() || fy.vtk.part != GrainVtk::Part::vector_y)
      throw std::logic_error(std::string("grain field ") + f.name + ": a vector's x part is not followed by its y part");
    const auto& vx = std::get<std::vector<double> GrainArrays::*>(f.member);
    const auto& vy = std::get<std::vector<double> GrainArrays::*>(fy.member);
    std::vector<Vec2> v(gr.size());
    for (std::size_t g = 0; g < v.size(); ++g) v[g] = {(gr.*vx)[g], (gr.*vy)[g]};
    d.point_vectors(f.vtk.name, v);
    return;
  }
  visit_field(f, gr, [&](const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::vector<double>>)
      d.point_scalars(f.vtk.name, v);
    else
      d.point_ints(f.vtk.name, std::vector<std::int32_t>(v.begin(), v.end()));
  });
}

}  // namespace

PolyData grains_dataset(const Scene& s, const std::vector<Vec2>& displacement) {
  const auto& gr = s.grains;
  const std::size_t n = gr.size();
  PolyData d(PolyData::Cells::vertices);
  d.time_value(s.time);
  std::vector<Vec2> velocity(n), disp(n);
  std::vector<std::int32_t> id(n);
  for (std::size_t g = 0; g < n; ++g) {
    const Vec2 x{gr.x[g], gr.y[g]};
    d.add_point(x);
    const Vec2 fluctuation{gr.vx[g], gr.vy[g]};
    // In a periodic cell the stored velocity is the fluctuation; the grain moves at L x + v.
    velocity[g] = s.cell.periodic ? fluctuation + s.cell.velocity_gradient * x : fluctuation;
    disp[g] = g < displacement.size() ? displacement[g] : Vec2{};
    id[g] = static_cast<std::int32_t>(g);
  }
  // The arrays by rank: the table's fields and the three derived ones (grain id, velocity,
  // displacement).
  const std::span<const GrainField> fields = grain_fields();
  int rank_count = kVtkRankDisplacement + 1;
  for (const GrainField& f : fields) rank_count = std::max(rank_count, f.vtk.rank + 1);
  for (int rank = 0; rank < rank_count; ++rank) {
    if (rank == kVtkRankGrainId) d.point_ints("grain", id);
    if (rank == kVtkRankVelocity) d.point_vectors("velocity", velocity);
    if (rank == kVtkRankDisplacement) d.point_vectors("displacement", disp);
    for (const GrainField& f : fields)
      if (f.vtk.rank == rank) add_grain_field(d, f, fields, gr);
  }
  return d;
}

PolyData contacts_dataset(const Scene& s) {
  const ContactNetwork c = contact_network(s);
  PolyData d(PolyData::Cells::lines);
  d.time_value(s.time);
  std::vector<Vec2> fn_vec(c.size()), fs_vec(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    d.add_line({d.add_point(c.from[i]), d.add_point(c.to[i])});
    const Vec2 n = c.normal[i], t{-n.y, n.x};
    fn_vec[i] = c.fn[i] * n;
    fs_vec[i] = c.fs[i] * t;
  }
  d.cell_vectors("normal", c.normal);
  d.cell_vectors("normal_force", fn_vec);
  d.cell_vectors("shear_force", fs_vec);
  d.cell_scalars("fn", c.fn);
  d.cell_scalars("fs", c.fs);
  d.cell_scalars("overlap", c.overlap);
  d.cell_scalars("friction_limit", c.friction_limit);
  d.cell_flags("sliding", c.sliding);
  d.cell_ints("element_a", c.element_a);
  d.cell_ints("element_b", c.element_b);
  d.cell_ints("grain_a", c.grain_a);
  d.cell_ints("grain_b", c.grain_b);
  d.cell_ints("wall", c.wall);
  return d;
}

PolyData boundary_dataset(const Scene& s) {
  PolyData d(PolyData::Cells::lines);
  d.time_value(s.time);
  std::vector<std::int32_t> wall;
  std::vector<Vec2> force, velocity;
  // A wall is an infinite line: drawn across the elements' bounding box, enlarged by its half
  // diagonal so that it reaches past the grains whatever its angle.
  Vec2 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max()}, hi{-lo.x, -lo.y};
  const auto& el = s.elements;
  for (std::size_t e = 0; e < el.size(); ++e) {
    lo = {std::min(lo.x, el.wx[e] - el.radius[e]), std::min(lo.y, el.wy[e] - el.radius[e])};
    hi = {std::max(hi.x, el.wx[e] + el.radius[e]), std::max(hi.y, el.wy[e] + el.radius[e])};
  }
  if (el.size() == 0) lo = hi = Vec2{};
  const Vec2 centre = 0.5 * (lo + hi);
  const double half = std::max(norm(hi - lo), 1e-9);
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    const Wall& wl = s.walls[w];
    const Vec2 t{-wl.normal.y, wl.normal.x};
    const Vec2 foot = centre - dot(centre - wl.point, wl.normal) * wl.normal;
    d.add_line({d.add_point(foot - half * t), d.add_point(foot + half * t)});
    wall.push_back(static_cast<std::int32_t>(w));
    force.push_back(wl.force);
    velocity.push_back(wl.velocity);
  }
  if (s.cell.periodic) {
    // The cell's outline: corners 0, h1, h1 + h2, h2 (the collider wraps into reduced [0, 1)^2).
    const Mat2& h = s.cell.h;
    const Vec2 e1{h.xx, h.yx}, e2{h.xy, h.yy};
    const std::int64_t p0 = d.add_point({0.0, 0.0}), p1 = d.add_point(e1), p2 = d.add_point(e1 + e2), p3 = d.add_point(e2);
    d.add_line({p0, p1, p2, p3, p0});
    wall.push_back(-1);
    force.push_back({});
    velocity.push_back({});
  }
  d.cell_ints("wall", wall);
  d.cell_vectors("force", force);
  d.cell_vectors("velocity", velocity);
  return d;
}

void write_vtk_frame(const Scene& s, const std::vector<Vec2>& displacement, const fs::path& stem) {
  const std::string base = stem.string();
  write_vtp(elements_dataset(s), base + "_elements.vtp");
  write_vtp(grains_dataset(s, displacement), base + "_grains.vtp");
  write_vtp(contacts_dataset(s), base + "_contacts.vtp");
  write_vtp(boundary_dataset(s), base + "_boundary.vtp");
}

namespace {

std::string frame_name(const char* dataset, long long step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "vtk/%s_%012lld.vtp", dataset, step);
  return buf;
}

long long frame_step(const std::string& file) {
  const std::size_t us = file.rfind('_'), dot = file.rfind(".vtp");
  if (us == std::string::npos || dot == std::string::npos || dot < us) return -1;
  return std::atoll(file.substr(us + 1, dot - us - 1).c_str());
}

}  // namespace

fs::path VtkSeries::collection(int k) const { return dir_ / (std::string("vtk_") + kDatasets[k] + ".pvd"); }

void VtkSeries::resume(long long step, long long run_start) {
  if (!enabled()) return;
  // The frames the run wrote up to its checkpoint: its first step, then every interval.
  std::vector<long long> expected{run_start};
  for (long long f = (run_start / interval_ + 1) * interval_; f <= step; f += interval_) expected.push_back(f);
  std::vector<PvdEntry> kept[4];
  for (int k = 0; k < 4; ++k) {
    const fs::path pvd = collection(k);
    std::vector<long long> listed;
    std::error_code ec;
    for (const PvdEntry& e : read_pvd(pvd))
      if (const long long f = frame_step(e.file); f <= step) {
        kept[k].push_back(e);
        listed.push_back(f);
      }
    // A collection or frames removed since (or a collection of another run) would continue as a
    // series with holes, or listing frames that do not exist: refused, before anything is written.
    auto refuse = [&](const std::string& why) {
      throw InputError(pvd.string(), "--resume",
                       why + ": the VTK series up to the checkpoint's step " + std::to_string(step) +
                           " cannot be continued exactly (run again without --resume)");
    };
    if (listed != expected)
      refuse("lists " + std::to_string(listed.size()) + " frames up to step " + std::to_string(step) + ", the run wrote " +
             std::to_string(expected.size()) + (fs::exists(fs::symlink_status(pvd, ec)) ? "" : " (the collection is missing)"));
    for (const PvdEntry& e : kept[k])
      if (!fs::is_regular_file(fs::symlink_status(dir_ / e.file, ec)))
        refuse("lists " + e.file + ", which is missing or not a regular file");
  }
  for (int k = 0; k < 4; ++k) {
    entries_[k] = std::move(kept[k]);
    const std::string text = pvd_text(entries_[k]);
    write_file_atomic(collection(k), text);  // the frames after the checkpoint go (they are written again)
    pvd_bytes_[k] = text.size();
  }
  last_step_ = expected.back();
}

void VtkSeries::write(const Scene& s, const std::vector<Vec2>& displacement) {
  if (last_step_ == s.step) return;
  std::error_code ec;
  fs::create_directories(dir_ / "vtk", ec);
  if (ec) throw OutputError("cannot create " + (dir_ / "vtk").string() + ": " + ec.message());
  const PolyData data[4] = {elements_dataset(s), grains_dataset(s, displacement), contacts_dataset(s),
                            boundary_dataset(s)};
  for (int k = 0; k < 4; ++k) {
    const std::string file = frame_name(kDatasets[k], s.step);
    write_vtp(data[k], dir_ / file);
    entries_[k].push_back({s.time, file});
    pvd_bytes_[k] = append_pvd_entry(collection(k), pvd_bytes_[k], entries_[k].back(), entries_[k]);
  }
  last_step_ = s.step;
}

bool is_vtk_series_file(const std::string& name) {
  for (const char* d : kDatasets)
    if (name == std::string("vtk_") + d + ".pvd") return true;
  return false;
}

void clear_vtk_frames(const fs::path& run_dir) {
  std::error_code ec;
  const fs::path vtk = run_dir / "vtk";
  if (!fs::is_directory(vtk, ec)) return;
  for (const auto& entry : fs::directory_iterator(vtk, ec)) {
    const std::string name = entry.path().filename().string();
    const bool ours = name.size() > 4 && name.compare(name.size() - 4, 4, ".vtp") == 0 &&
                      std::any_of(std::begin(kDatasets), std::end(kDatasets),
                                  [&](const char* d) { return name.rfind(std::string(d) + "_", 0) == 0; });
    if (entry.is_regular_file(ec) && (ours || name.find(".tmp.") != std::string::npos)) {
      fs::remove(entry.path(), ec);
      if (ec) throw OutputError("cannot remove the earlier run's " + entry.path().string() + ": " + ec.message());
    }
  }
  fs::remove(vtk, ec);  // only if now empty (a user's own file keeps it)
}

}  // namespace clump2d
