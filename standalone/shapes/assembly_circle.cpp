#include "shapes/assembly_circle.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace clump2d {

namespace {

// Bucket grid over the disc's bounding square for the neighbour queries of the placement. Cells
// of at least twice the largest bounding radius: candidates of a trial position lie in the 3 x 3
// block around its cell.
class DiscGrid {
 public:
  DiscGrid(double size, double min_cell) : size_(size) {
    n_ = std::clamp(static_cast<int>(size / min_cell), 1, 4096);
    cells_.resize(static_cast<std::size_t>(n_) * n_);
  }
  int index(double v) const { return std::clamp(static_cast<int>(std::floor(v / size_ * n_)), 0, n_ - 1); }
  void insert(int id, double x, double y) { cells_[static_cast<std::size_t>(index(y)) * n_ + index(x)].push_back(id); }
  template <class F>
  void neighbours(double x, double y, F&& f) const {
    const int i0 = index(x), j0 = index(y);
    for (int j = std::max(0, j0 - 1); j <= std::min(n_ - 1, j0 + 1); ++j)
      for (int i = std::max(0, i0 - 1); i <= std::min(n_ - 1, i0 + 1); ++i)
        for (int id : cells_[static_cast<std::size_t>(j) * n_ + i]) f(id);
  }

 private:
  double size_;
  int n_ = 1;
  std::vector<std::vector<int>> cells_;
};

void world_of(const GrainType& t, double x, double y, double angle, std::vector<Circle>& out) {
  out.clear();
  const double c = std::cos(angle), s = std::sin(angle);
  for (const Circle& ci : t.circles) out.push_back({x + c * ci.x - s * ci.y, y + s * ci.x + c * ci.y, ci.r});
}

bool circles_overlap(const std::vector<Circle>& a, const std::vector<Circle>& b) {
  for (const Circle& p : a)
    for (const Circle& q : b) {
      const double dx = q.x - p.x, dy = q.y - p.y, rr = p.r + q.r;
      if (dx * dx + dy * dy < rr * rr) return true;
    }
  return false;
}

}  // namespace

double disc_radius_for(double grain_area, double solid_fraction) {
  return std::sqrt(grain_area / (solid_fraction * std::numbers::pi));
}

int place_grains_in_disc(Assembly& a, double radius, long max_attempts, Rng& rng) {
  const std::size_t n = a.grains.size();
  a.cell_x = a.cell_y = 2.0 * radius;
  a.boundary = "circle";
  std::vector<int> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int p, int q) {
    return a.types[a.grains[p].type].bounding_radius > a.types[a.grains[q].type].bounding_radius;
  });
  double rmax = 0.0;
  for (const GrainType& t : a.types) rmax = std::max(rmax, t.bounding_radius);
  DiscGrid grid(2.0 * radius, 2.0 * rmax);
  std::vector<Circle> wa, wb;
  for (std::size_t k = 0; k < n; ++k) {
    PlacedGrain& g = a.grains[static_cast<std::size_t>(order[k])];
    const GrainType& ti = a.types[g.type];
    // The bounding circle of the grain inside the disc: its centroid within radius - bounding_radius.
    const double reach = radius - ti.bounding_radius;
    bool ok = false;
    for (long attempt = 0; attempt < max_attempts && reach > 0.0 && !ok; ++attempt) {
      ++a.report.attempts;
      // Uniform in the disc of radius `reach` (area-uniform: r = reach sqrt(u)).
      const double r = reach * std::sqrt(rng.uniform()), phi = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const double x = radius + r * std::cos(phi), y = radius + r * std::sin(phi);
      const double angle = rng.uniform(-std::numbers::pi, std::numbers::pi);
      world_of(ti, x, y, angle, wa);
      bool clash = false;
      grid.neighbours(x, y, [&](int j) {
        if (clash) return;
        const PlacedGrain& o = a.grains[static_cast<std::size_t>(j)];
        const GrainType& tj = a.types[o.type];
        const double dx = o.x - x, dy = o.y - y, rr = ti.bounding_radius + tj.bounding_radius;
        if (dx * dx + dy * dy >= rr * rr) return;
        world_of(tj, o.x, o.y, o.angle, wb);
        clash = circles_overlap(wa, wb);
      });
      if (clash) continue;
      g.x = x;
      g.y = y;
      g.angle = angle;
      grid.insert(order[k], x, y);
      ok = true;
    }
    if (!ok) return static_cast<int>(k);
  }
  return -1;
}

DiscCheck check_inside_disc(const Assembly& a) {
  DiscCheck c;
  const double cx = 0.5 * a.cell_x, cy = 0.5 * a.cell_y, radius = 0.5 * a.cell_x;
  std::vector<Circle> w;
  for (const PlacedGrain& g : a.grains) {
    world_of(a.types[g.type], g.x, g.y, g.angle, w);
    double out = 0.0;
    for (const Circle& ci : w) out = std::max(out, std::hypot(ci.x - cx, ci.y - cy) + ci.r - radius);
    if (out > 1e-12) {
      ++c.outside;
      c.max_protrusion = std::max(c.max_protrusion, out);
    }
  }
  return c;
}

}  // namespace clump2d
