#include "shapes/decompose_cost.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace clump2d {

void WorkMeter::spent(const char* stage) const {
  throw DecompositionCostError(std::string(stage));
}

namespace {
// Distance from p to the segment ab.
double segment_distance(Point p, Point a, Point b) {
  const double ex = b.x - a.x, ey = b.y - a.y, len2 = ex * ex + ey * ey;
  const double t = len2 > 0.0 ? std::clamp(((p.x - a.x) * ex + (p.y - a.y) * ey) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(a.x + t * ex - p.x, a.y + t * ey - p.y);
}
}  // namespace

std::vector<Point> simplify_ring(const std::vector<Point>& ring, double epsilon, double* deviation) {
  const std::size_t n = ring.size();
  double worst = 0.0;
  if (n <= 3) {
    if (deviation) *deviation = 0.0;
    return ring;
  }
  // Two anchors (vertex 0 and the vertex farthest from it) split the ring into two open chains.
  std::size_t far = 0;
  double far_d = -1.0;
  for (std::size_t i = 1; i < n; ++i) {
    const double d = std::hypot(ring[i].x - ring[0].x, ring[i].y - ring[0].y);
    if (d > far_d) {
      far_d = d;
      far = i;
    }
  }
  std::vector<char> keep(n, 0);
  keep[0] = keep[far] = 1;
  // Iterative (an explicit stack: 1e5 vertices would be as deep as recursion goes).
  std::vector<std::pair<std::size_t, std::size_t>> stack = {{0, far}, {far, n}};
  while (!stack.empty()) {
    const auto [i0, i1] = stack.back();  // chain i0 .. i1 (index i1 taken mod n)
    stack.pop_back();
    const Point a = ring[i0], b = ring[i1 % n];
    double best = -1.0;
    std::size_t at = i0;
    for (std::size_t k = i0 + 1; k < i1; ++k) {
      const double d = segment_distance(ring[k], a, b);
      if (d > best) {
        best = d;
        at = k;
      }
    }
    if (best > epsilon) {
      keep[at] = 1;
      stack.push_back({i0, at});
      stack.push_back({at, i1});
    } else if (best > worst) {
      worst = best;
    }
  }
  std::vector<Point> out;
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) out.push_back(ring[i]);
  if (deviation) *deviation = worst;
  return out;
}

double decomposition_work_estimate(const std::vector<Point>& ring, double tolerance, double min_radius) {
  const Bounds box = bounds_of(ring);
  const double xmin = box.xmin, xmax = box.xmax, ymin = box.ymin, ymax = box.ymax;
  const double v = static_cast<double>(ring.size());
  const double w = xmax - xmin, h = ymax - ymin;
  // The candidate grid (spacing min(tol / 2, 0.02)) and the interior targets (0.04), each point
  // tested against every edge twice (inside, distance); the corner bisectors' candidates (up to
  // 1 / ln 1.15 ln(0.5 / r) per vertex); one coverage round, every candidate against every target.
  const double hc = std::min(0.5 * tolerance, 0.02);
  const double grid = std::ceil(w / hc) * std::ceil(h / hc);
  const double interior = std::ceil(w / 0.04) * std::ceil(h / 0.04);
  const double per_corner = std::log(0.5 / std::max(min_radius - 0.5 * tolerance, 1e-3)) / std::log(1.15);
  const double corner = v * std::max(per_corner, 0.0);
  const double inside = std::numbers::pi / 4.0 / std::max(w * h, 1e-300);  // the unit-area ring's share
  const double targets = perimeter(ring) / (tolerance / 3.0) + v + interior * std::min(inside, 1.0);
  return 2.0 * v * (grid + interior + corner) + (grid * std::min(inside, 1.0) + corner) * targets;
}

std::string decomposition_cost_reason(double estimate, double budget, const std::string& stage, double tolerance,
                                      double min_radius, std::size_t vertices) {
  char b[520];
  char need[96];
  if (estimate > 0.0) std::snprintf(need, sizeof need, "an estimated %.3g evaluations up front", estimate);
  else std::snprintf(need, sizeof need, "more than its budget of evaluations (spent in %s)", stage.c_str());
  std::snprintf(b, sizeof b,
                "decomposing this outline of %zu vertices at fidelity %g (min_radius %g) needs %s, above the budget "
                "of %.3g (a few seconds of work; standalone/shapes/decompose_cost.hpp): raise fidelity or min_radius, "
                "or simplify the outline",
                vertices, tolerance, min_radius, need, budget);
  return b;
}

}  // namespace clump2d
