#include "plugin/verlet_collider.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/cell_collapse_error.hpp"
#include "core/parallel.hpp"
#include "core/state_io.hpp"

namespace clump2d {

VerletCollider::VerletCollider(ParamValues p) : Engine(std::move(p)) {}

std::vector<ParamSpec> VerletCollider::param_specs() {
  return {
      number("skin", "m", 0.0, 0.0, 1e9,
             "Verlet distance added to the contact range; 0 = skin_factor times the largest element radius"),
      // 0.05: a shorter list per step against more frequent rebuilds; on the dense clump
      // assemblies the quasi-static shear is fastest near it and a fast compaction still rebuilds
      // rarely (docs/speed.md has the ladder). The list is exact at any skin.
      number("skin_factor", "-", 0.05, 0.0, 10.0,
             "skin as a fraction of the largest element radius when skin = 0", true),
  };
}

void VerletCollider::setup(Scene& scene) {
  max_radius_ = 0.0;
  for (double r : scene.elements.radius) max_radius_ = std::max(max_radius_, r);
  skin_ = params_.number("skin");
  if (skin_ <= 0.0) skin_ = params_.number("skin_factor") * max_radius_;
  scene.pair_range = 2.0 * max_radius_ + skin_;
  if (restored_ && ref_gx_.size() == scene.grains.size() && ref_wall_points_.size() == scene.walls.size()) {
    // The list and its references come from the state: the next rebuild happens when it would
    // have in the run that wrote it.
    restored_ = false;
    compute_grain_reach(scene);
    scene.pairs_valid = true;
    scene.pairs_changed();
    return;
  }
  restored_ = false;
  scene.pairs_valid = false;
  rebuild(scene);
}

void VerletCollider::compute_grain_reach(const Scene& scene) {
  const auto& gr = scene.grains;
  const auto& el = scene.elements;
  grain_reach_.assign(gr.size(), 0.0);
  for (std::size_t g = 0; g < gr.size(); ++g) {
    const int e0 = gr.first_element[g], e1 = e0 + gr.element_count[g];
    for (int e = e0; e < e1; ++e) grain_reach_[g] = std::max(grain_reach_[g], std::hypot(el.ox[e], el.oy[e]));
  }
}

void VerletCollider::save_state(StateWriter& w) const {
  w.f64s(ref_gx_);
  w.f64s(ref_gy_);
  w.f64s(ref_theta_);
  std::vector<double> walls;
  for (const Vec2& p : ref_wall_points_) {
    walls.push_back(p.x);
    walls.push_back(p.y);
  }
  w.f64s(walls);
  for (double v : {ref_h_inverse_.xx, ref_h_inverse_.xy, ref_h_inverse_.yx, ref_h_inverse_.yy}) w.f64(v);
  w.i64(rebuilds_);
}

void VerletCollider::load_state(StateReader& r) {
  // A NaN reference position would never exceed the skin (comparisons with NaN are false): the
  // list would never rebuild and new contacts would be missed without a word.
  ref_gx_ = r.finite_f64s("verlet_collider.ref_x");
  ref_gy_ = r.finite_f64s("verlet_collider.ref_y");
  ref_theta_ = r.finite_f64s("verlet_collider.ref_theta");
  const std::vector<double> walls = r.finite_f64s("verlet_collider.ref_walls");
  ref_wall_points_.clear();
  for (std::size_t i = 0; i + 1 < walls.size(); i += 2) ref_wall_points_.push_back({walls[i], walls[i + 1]});
  ref_h_inverse_.xx = r.finite_f64("verlet_collider.ref_h_inverse.xx");
  ref_h_inverse_.xy = r.finite_f64("verlet_collider.ref_h_inverse.xy");
  ref_h_inverse_.yx = r.finite_f64("verlet_collider.ref_h_inverse.yx");
  ref_h_inverse_.yy = r.finite_f64("verlet_collider.ref_h_inverse.yy");
  rebuilds_ = r.i64();
  restored_ = ref_gx_.size() == ref_gy_.size() && ref_gx_.size() == ref_theta_.size();
}

void VerletCollider::step(Scene& scene) {
  if (!scene.pairs_valid || needs_rebuild(scene)) rebuild(scene);
}

// A pair outside the list at the last rebuild was farther apart than r_a + r_b + skin. Its gap can
// shrink by the two elements' non-affine displacements plus the cell's affine stretch of the
// separation, (F - I) sep with F = H H0^-1 and |sep| >= the range; a rebuild before their sum
// reaches the skin keeps every contact in the list (the Verlet condition).
//
// The element displacements are bounded per grain, not computed per element (10x fewer terms on
// ~10-element clumps): an element at body offset o moves non-affinely by
//   x_e - F x_e0 = (X - F X0) + (R(theta) - R(theta0)) o + (I - F) R(theta0) o,
// so |x_e - F x_e0| <= |X - F X0| + (|theta - theta0| + |F - I|_F) rho, with rho the grain's largest
// element offset |o| (|R(a) - R(b)| = 2 |sin((a - b)/2)| <= |a - b|; the Frobenius norm bounds the
// spectral one). Slightly conservative (a rebuild a little earlier), never late.
bool VerletCollider::needs_rebuild(const Scene& scene) const {
  const auto& gr = scene.grains;
  const std::size_t n = gr.size();
  const Mat2 f = scene.cell.periodic ? scene.cell.h * ref_h_inverse_ : Mat2::identity();
  const Mat2 strain = f - Mat2::identity();
  const double frob = std::sqrt(strain.xx * strain.xx + strain.xy * strain.xy + strain.yx * strain.yx +
                                strain.yy * strain.yy);
  double max_d = 0.0;
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(n);
  const int threads = scene.elements.size() >= min_parallel_items() ? step_threads() : 1;
  // max is exact in any order: the result does not depend on the thread count.
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : max_d) if (threads > 1)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    const std::size_t g = static_cast<std::size_t>(i);
    const Vec2 mapped = f * Vec2{ref_gx_[g], ref_gy_[g]};
    const double dx = gr.x[g] - mapped.x, dy = gr.y[g] - mapped.y;
    const double d = std::sqrt(dx * dx + dy * dy) + (std::fabs(gr.theta[g] - ref_theta_[g]) + frob) * grain_reach_[g];
    max_d = std::max(max_d, d);
  }
  if (2.0 * max_d + frob * (2.0 * max_radius_ + skin_) >= skin_) return true;
  double max_wall = 0.0;
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const Wall& wall = scene.walls[w];
    max_wall = std::max(max_wall, std::fabs(dot(wall.point - ref_wall_points_[w], wall.normal)));
  }
  return !scene.walls.empty() && max_d + max_wall >= skin_;
}

// Brings every grain back into the periodic cell (reduced coordinates in [0,1)). Fluctuation
// velocities are unchanged: images move with the cell.
void VerletCollider::wrap_grains(Scene& scene) {
  if (!scene.cell.periodic) return;
  const Mat2 hinv = scene.cell.h.inverse();
  auto& gr = scene.grains;
  for (std::size_t g = 0; g < gr.size(); ++g) {
    const Vec2 s = hinv * Vec2{gr.x[g], gr.y[g]};
    const double kx = std::floor(s.x), ky = std::floor(s.y);
    if (kx != 0.0 || ky != 0.0) {
      const Vec2 shift = scene.image_offset(static_cast<int>(kx), static_cast<int>(ky));
      gr.x[g] -= shift.x;
      gr.y[g] -= shift.y;
      scene.update_element_positions(g);
    }
  }
}

// A rebuild: wrap the grains into the cell, bin the elements into a cell list, list the candidate
// pairs, carry the persisting pairs' records and histories over, list the element-wall
// candidates, and keep the reference state of the Verlet test.
void VerletCollider::rebuild(Scene& scene) {
  ++rebuilds_;
  wrap_grains(scene);
  const CellGrid grid = plan_grid(scene);
  bin_elements(scene, grid);
  find_pairs(scene, grid);
  carry_pair_history(scene);
  find_wall_pairs(scene);
  take_reference(scene);
  scene.pairs_valid = true;
}

VerletCollider::CellGrid VerletCollider::plan_grid(const Scene& scene) const {
  // Cell list. Periodic: cells tile the unit square of reduced coordinates, with at least 3 per
  // direction so each neighbour cell is visited once and each pair has a unique image. Open
  // domain: cells tile the bounding box of the elements.
  CellGrid g;
  g.periodic = scene.cell.periodic;
  const auto& el = scene.elements;
  const int n = static_cast<int>(el.size());
  const double range = 2.0 * max_radius_ + skin_;  // largest centre distance that can make a pair
  if (g.periodic) {
    const Mat2& h = scene.cell.h;
    const double area = std::fabs(h.det());
    const double width_x = area / std::hypot(h.xy, h.yy);  // distance between the edges along column 1
    const double width_y = area / std::hypot(h.xx, h.yx);
    // Cells per direction, in double first: a cell far larger than its grains (1e300 m, or tiny
    // radii) must not overflow int. More than max(16 n, 2^20) cells in all would be empty memory:
    // then both counts shrink by the same factor (cells only grow, so no pair is missed).
    double fx = std::floor(width_x / range), fy = std::floor(width_y / range);
    const double max_cells = std::max(16.0 * n, 1048576.0);
    if (fx >= 3.0 && fy >= 3.0 && fx * fy > max_cells) {
      const double shrink = std::sqrt(fx * fy / max_cells);
      fx = std::max(3.0, std::floor(fx / shrink));
      fy = std::max(3.0, std::floor(fy / shrink));
      fx = std::min(fx, max_cells / 3.0);
      fy = std::min(fy, max_cells / 3.0);
    }
    g.nx = fx >= 3.0 ? static_cast<int>(fx) : 0;
    g.ny = fy >= 3.0 ? static_cast<int>(fy) : 0;
    if (g.nx < 3 || g.ny < 3)
      throw CellCollapseError("periodic cell too small for the largest element: each cell width must exceed 3 x (2 r_max + skin) = " +
                               std::to_string(3 * range) + " m");
    g.to_reduced = h.inverse();
  } else if (n > 0) {
    double x0 = el.wx[0], x1 = x0, y0 = el.wy[0], y1 = y0;
    for (int e = 0; e < n; ++e) {
      x0 = std::min(x0, el.wx[e]);
      x1 = std::max(x1, el.wx[e]);
      y0 = std::min(y0, el.wy[e]);
      y1 = std::max(y1, el.wy[e]);
    }
    g.origin = {x0, y0};
    // Cap the grid at ~4 cells per element so a few far-flung elements cannot blow up memory.
    const double cap = std::sqrt(4.0 * n + 16.0);
    // floor(span / range) cells, not one more: a cell must be at least `range` wide, else the 3x3
    // neighbourhood misses pairs two cells apart that are still within range.
    g.nx = static_cast<int>(std::clamp((x1 - x0) / range, 1.0, std::floor(cap)));
    g.ny = static_cast<int>(std::clamp((y1 - y0) / range, 1.0, std::floor(cap)));
    const double sx = (x1 - x0) / g.nx + 1e-300, sy = (y1 - y0) / g.ny + 1e-300;
    g.to_reduced = {1.0 / (sx * g.nx) * (x1 > x0 ? 1.0 : 0.0), 0.0, 0.0, 1.0 / (sy * g.ny) * (y1 > y0 ? 1.0 : 0.0)};
  }
  return g;
}

void VerletCollider::bin_elements(const Scene& scene, const CellGrid& grid) {
  const auto& el = scene.elements;
  const int n = static_cast<int>(el.size());
  const int nx = grid.nx, ny = grid.ny;
  const bool periodic = grid.periodic;
  const Mat2& to_reduced = grid.to_reduced;
  const Vec2 origin = grid.origin;
  const int ncells = nx * ny;
  // Bin the elements: cell of the wrapped position (periodic: reduced coordinates s, wrapped by
  // floor(s) cell vectors; open: clamped into the grid), then a counting sort by cell.
  cell_of_.resize(static_cast<std::size_t>(n));
  element_shift_x_.assign(static_cast<std::size_t>(n), 0);
  element_shift_y_.assign(static_cast<std::size_t>(n), 0);
  for (int e = 0; e < n; ++e) {
    const Vec2 s = to_reduced * (Vec2{el.wx[e], el.wy[e]} - origin);
    int cx, cy;
    if (periodic) {
      const double kx = std::floor(s.x), ky = std::floor(s.y);
      element_shift_x_[e] = static_cast<int>(kx);
      element_shift_y_[e] = static_cast<int>(ky);
      cx = std::min(nx - 1, static_cast<int>((s.x - kx) * nx));
      cy = std::min(ny - 1, static_cast<int>((s.y - ky) * ny));
    } else {
      cx = std::clamp(static_cast<int>(std::floor(s.x * nx)), 0, nx - 1);
      cy = std::clamp(static_cast<int>(std::floor(s.y * ny)), 0, ny - 1);
    }
    cell_of_[e] = cy * nx + cx;
  }
  cell_begin_.assign(static_cast<std::size_t>(ncells) + 1, 0);
  for (int e = 0; e < n; ++e) ++cell_begin_[static_cast<std::size_t>(cell_of_[e]) + 1];
  for (int c = 0; c < ncells; ++c) cell_begin_[c + 1] += cell_begin_[c];
  sorted_element_.resize(static_cast<std::size_t>(n));
  sorted_x_.resize(static_cast<std::size_t>(n));
  sorted_y_.resize(static_cast<std::size_t>(n));
  sorted_r_.resize(static_cast<std::size_t>(n));
  sorted_grain_.resize(static_cast<std::size_t>(n));
  sorted_shift_x_.resize(static_cast<std::size_t>(n));
  sorted_shift_y_.resize(static_cast<std::size_t>(n));
  {
    cell_fill_.assign(cell_begin_.begin(), cell_begin_.end() - 1);
    for (int e = 0; e < n; ++e) {  // ascending e: each cell keeps element order
      const int k = cell_fill_[cell_of_[e]]++;
      const Vec2 shift = scene.image_offset(element_shift_x_[e], element_shift_y_[e]);
      sorted_element_[k] = e;
      sorted_x_[k] = el.wx[e] - shift.x;
      sorted_y_[k] = el.wy[e] - shift.y;
      sorted_r_[k] = el.radius[e];
      sorted_grain_[k] = el.grain[e];
      sorted_shift_x_[k] = element_shift_x_[e];
      sorted_shift_y_[k] = element_shift_y_[e];
    }
  }

}

void VerletCollider::find_pairs(const Scene& scene, const CellGrid& grid) {
  const int nx = grid.nx, ny = grid.ny;
  const bool periodic = grid.periodic;
  // Candidate pairs: each cell against itself and four of its neighbours ((1,0), (-1,1), (0,1),
  // (1,1)), so every unordered pair of neighbouring cells is visited once; with at least 3 cells
  // a direction (periodic) the neighbours of a cell are distinct cells and the image of each pair
  // is unique: the neighbour's wrap (ix, iy) in wrapped positions. For the elements' own positions
  // (x = wrapped + H shift) that is image (ix, iy) + shift_a - shift_b of b, as the pair stores it:
  // no rounding per pair. Distance is always tested exactly.
  new_pairs_.clear();
  const auto& blocked = scene.grains.blocked;
  static constexpr int kForward[5][2] = {{0, 0}, {1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (int cy = 0; cy < ny; ++cy)
    for (int cx = 0; cx < nx; ++cx) {
      const int c = cy * nx + cx;
      const int i0 = cell_begin_[c], i1 = cell_begin_[c + 1];
      if (i0 == i1) continue;
      for (const auto& off : kForward) {
        int bx = cx + off[0], by = cy + off[1], ix = 0, iy = 0;
        if (periodic) {
          if (bx < 0) { bx += nx; ix = -1; }
          if (bx >= nx) { bx -= nx; ix = 1; }
          if (by >= ny) { by -= ny; iy = 1; }
        } else if (bx < 0 || bx >= nx || by >= ny) {
          continue;
        }
        const bool same_cell = off[0] == 0 && off[1] == 0;
        const int d = by * nx + bx;
        const int j1 = cell_begin_[d + 1];
        const Vec2 wrap = scene.image_offset(ix, iy);
        for (int i = i0; i < i1; ++i) {
          const double xi = sorted_x_[i] - wrap.x, yi = sorted_y_[i] - wrap.y, ri = sorted_r_[i] + skin_;
          const int gi = sorted_grain_[i];
          for (int j = same_cell ? i + 1 : cell_begin_[d]; j < j1; ++j) {
            const int gj = sorted_grain_[j];
            if (gi == gj) continue;
            const double dx = sorted_x_[j] - xi, dy = sorted_y_[j] - yi, reach = ri + sorted_r_[j];
            if (dx * dx + dy * dy >= reach * reach) continue;
            if (mutually_excluded(blocked[gi], blocked[gj])) continue;  // the collider exclusion, scene.hpp
            ElementPair p;
            p.a = sorted_element_[i];
            p.b = sorted_element_[j];
            int img_x = ix + sorted_shift_x_[i] - sorted_shift_x_[j], img_y = iy + sorted_shift_y_[i] - sorted_shift_y_[j];
            if (p.a > p.b) {
              std::swap(p.a, p.b);
              img_x = -img_x;
              img_y = -img_y;
            }
            p.image_x = static_cast<std::int16_t>(img_x);
            p.image_y = static_cast<std::int16_t>(img_y);
            new_pairs_.push_back(p);
          }
        }
      }
    }
  // Each pair is found once (above); the sort puts the list in the (a, b) order the passes and the
  // history carry-over below rely on, and unique() is a guard only.
  std::sort(new_pairs_.begin(), new_pairs_.end(), pair_order_less);
  new_pairs_.erase(std::unique(new_pairs_.begin(), new_pairs_.end(),
                               [](const ElementPair& l, const ElementPair& r) { return l.a == r.a && l.b == r.b; }),
                   new_pairs_.end());

}

void VerletCollider::carry_pair_history(Scene& scene) {
  // Carry the history of persisting pairs (the record's touching flag and forces, and the laws'
  // history row). The old list is in the collider's order (touching pairs first, then the others,
  // each part by (a, b)) or, after a state load or a renumbering, in (a, b) order alone: one merge
  // per ascending run of it (two at most from here).
  scene.ensure_history_layout();
  const std::size_t stride = scene.history_layout.stride();
  new_history_.assign(new_pairs_.size() * stride, 0.0);
  {
    const auto& old = scene.pairs;
    const double* old_history = scene.pair_history.data();
    std::size_t run_begin = 0;
    while (run_begin < old.size()) {
      std::size_t run_end = run_begin + 1;
      while (run_end < old.size() && pair_order_less(old[run_end - 1], old[run_end])) ++run_end;
      std::size_t i = run_begin;
      for (std::size_t j = 0; j < new_pairs_.size(); ++j) {
        ElementPair& p = new_pairs_[j];
        while (i < run_end && pair_order_less(old[i], p)) ++i;
        if (i == run_end) break;
        if (old[i].a == p.a && old[i].b == p.b) {
          p.touching = old[i].touching;
          p.normal_force = old[i].normal_force;
          p.shear_force = old[i].shear_force;
          std::copy_n(old_history + i * stride, stride, new_history_.data() + j * stride);
        }
      }
      run_begin = run_end;
    }
  }
  // Touching pairs first (stable: each part keeps (a, b) order), their history rows with them.
  // Their records and rows, read and written by the laws every step, are then one contiguous
  // stream each instead of one line in ten of the list (docs/speed.md). The old list's buffers,
  // no longer needed, take the result: two lists' worth of memory at most.
  {
    std::vector<ElementPair>& out = scene.pairs;
    std::vector<double>& out_history = scene.pair_history;
    out.clear();
    out_history.clear();
    for (int part = 0; part < 2; ++part)
      for (std::size_t j = 0; j < new_pairs_.size(); ++j)
        if ((new_pairs_[j].touching != 0) == (part == 0)) {
          out.push_back(new_pairs_[j]);
          out_history.insert(out_history.end(), new_history_.begin() + static_cast<std::ptrdiff_t>(j * stride),
                             new_history_.begin() + static_cast<std::ptrdiff_t>((j + 1) * stride));
        }
  }
  scene.sync_pair_keys();

}

void VerletCollider::find_wall_pairs(Scene& scene) {
  const auto& el = scene.elements;
  const int n = static_cast<int>(el.size());
  const std::size_t stride = scene.history_layout.stride();
  // Element-wall candidates.
  new_wall_pairs_.clear();
  for (int w = 0; w < static_cast<int>(scene.walls.size()); ++w) {
    const Wall& wall = scene.walls[w];
    for (int e = 0; e < n; ++e) {
      const double gap = dot(Vec2{el.wx[e], el.wy[e]} - wall.point, wall.normal) - el.radius[e];
      if (gap < skin_) {
        WallPair p;
        p.element = e;
        p.wall = w;
        new_wall_pairs_.push_back(p);
      }
    }
  }
  {
    std::size_t i = 0;
    const auto& old = scene.wall_pairs;
    new_wall_history_.assign(new_wall_pairs_.size() * stride, 0.0);
    for (std::size_t j = 0; j < new_wall_pairs_.size(); ++j) {
      WallPair& p = new_wall_pairs_[j];
      while (i < old.size() && wall_pair_order_less(old[i], p)) ++i;
      if (i < old.size() && old[i].wall == p.wall && old[i].element == p.element) {
        p.touching = old[i].touching;
        p.normal_force = old[i].normal_force;
        p.shear_force = old[i].shear_force;
        std::copy_n(scene.wall_pair_history.data() + i * stride, stride, new_wall_history_.data() + j * stride);
      }
    }
  }
  scene.wall_pair_history.swap(new_wall_history_);
  scene.wall_pairs.swap(new_wall_pairs_);

}

void VerletCollider::take_reference(const Scene& scene) {
  // Reference state for the next Verlet test (after the wrap: the grains' current positions).
  // Recomputed at each rebuild (O(elements), as the reference copy): a test or a restart may have
  // changed the grains since setup.
  const auto& gr = scene.grains;
  compute_grain_reach(scene);
  ref_gx_.assign(gr.x.begin(), gr.x.end());
  ref_gy_.assign(gr.y.begin(), gr.y.end());
  ref_theta_.assign(gr.theta.begin(), gr.theta.end());
  ref_wall_points_.clear();
  for (const Wall& w : scene.walls) ref_wall_points_.push_back(w.point);
  ref_h_inverse_ = scene.cell.periodic ? scene.cell.h.inverse() : Mat2::identity();
}

}  // namespace clump2d
