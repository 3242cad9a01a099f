// Overlap geometry of an assembly under construction (internal to standalone/shapes): a cell grid
// over the periodic cell or box for neighbour queries, grains as placed (centroid, angle), and the
// overlap depth between two grains' circle sets. Used by the placement (random sequential
// addition), the overlap rule of `from` assemblies and count_overlaps (assembly.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "shapes/assembly.hpp"
#include "shapes/shape_library.hpp"

namespace clump2d {

// Cell grid over the periodic cell / box for neighbour queries.
class Grid {
 public:
  Grid(double lx, double ly, double min_cell, std::size_t expected) : lx_(lx), ly_(ly) {
    // In double first: a cell far wider than its grains must not overflow int.
    nx_ = std::max(1, static_cast<int>(std::min(lx / min_cell, 1e6)));
    ny_ = std::max(1, static_cast<int>(std::min(ly / min_cell, 1e6)));
    // Keep the number of cells proportionate to the grains (64k grains, tiny cells otherwise).
    while (static_cast<double>(nx_) * ny_ > 4.0 * static_cast<double>(expected) + 16) {
      nx_ = std::max(1, nx_ / 2);
      ny_ = std::max(1, ny_ / 2);
    }
    cells_.resize(static_cast<std::size_t>(nx_) * ny_);
  }
  int cx(double x) const { return std::clamp(static_cast<int>(std::floor(x / lx_ * nx_)), 0, nx_ - 1); }
  int cy(double y) const { return std::clamp(static_cast<int>(std::floor(y / ly_ * ny_)), 0, ny_ - 1); }
  void insert(int id, double x, double y) { cells_[static_cast<std::size_t>(cy(y)) * nx_ + cx(x)].push_back(id); }
  template <class F>
  void neighbours(double x, double y, bool periodic, F&& f) const {
    int i0 = cx(x), j0 = cy(y);
    int rx = nx_ >= 3 ? 1 : nx_, ry = ny_ >= 3 ? 1 : ny_;
    // With fewer than 3 cells in a direction every cell is a neighbour; visit each once.
    std::vector<int> is, js;
    if (nx_ < 3) for (int i = 0; i < nx_; ++i) is.push_back(i);
    else for (int d = -rx; d <= rx; ++d) {
      int i = i0 + d;
      if (periodic) i = (i + nx_) % nx_;
      else if (i < 0 || i >= nx_) continue;
      is.push_back(i);
    }
    if (ny_ < 3) for (int j = 0; j < ny_; ++j) js.push_back(j);
    else for (int d = -ry; d <= ry; ++d) {
      int j = j0 + d;
      if (periodic) j = (j + ny_) % ny_;
      else if (j < 0 || j >= ny_) continue;
      js.push_back(j);
    }
    for (int j : js)
      for (int i : is)
        for (int id : cells_[static_cast<std::size_t>(j) * nx_ + i]) f(id);
  }

 private:
  double lx_, ly_;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> cells_;
};

struct Placed {
  double x, y, angle;
};

// World circles of type t placed at p (into out, cleared first).
void world(const GrainType& t, const Placed& p, std::vector<Circle>& out);

// Largest overlap depth between two circle sets, the second shifted by (dx, dy); <= 0 if apart.
double pair_depth(const std::vector<Circle>& a, const std::vector<Circle>& b, double dx, double dy);

// Largest penetration of circle set a into the walls of the box [0, lx] x [0, ly]; <= 0 if inside.
double wall_depth(const std::vector<Circle>& a, double lx, double ly);

// The nearest periodic image of a separation d in a period l.
inline double min_image(double d, double l) { return d - l * std::round(d / l); }

// Overlapping grain pairs (and wall hits in a box) of grains placed with types type_of.
OverlapCount count_overlaps_impl(const std::vector<GrainType>& types, const std::vector<Placed>& grains,
                                 const std::vector<int>& type_of, double lx, double ly, bool periodic);

// Random sequential addition in the cell (periodic) or wall box (a.boundary), largest grains
// first: positions and angles of a.grains, whose types are set. Returns -1, or the rank (largest
// first) of the first grain that found no place in max_attempts trials.
int place_grains_in_box(Assembly& a, long max_attempts, Rng& rng);

}  // namespace clump2d
