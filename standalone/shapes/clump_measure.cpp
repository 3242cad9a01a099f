// Measurements of a clump against its outline (decompose.hpp): the union's boundary samples, the
// Hausdorff distance, the boundary ring the descriptors are measured on.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "shapes/decompose.hpp"

namespace clump2d {

std::vector<Point> sample_union_boundary(const std::vector<Circle>& circles, double spacing, WorkMeter* meter) {
  std::vector<Point> out;
  for (std::size_t i = 0; i < circles.size(); ++i) {
    const Circle& c = circles[i];
    int m = std::max(16, static_cast<int>(std::ceil(2 * std::numbers::pi * c.r / spacing)));
    if (meter) meter->charge(static_cast<double>(m) * static_cast<double>(circles.size()), "the clump boundary");
    for (int k = 0; k < m; ++k) {
      double a = 2 * std::numbers::pi * k / m;
      Point p{c.x + c.r * std::cos(a), c.y + c.r * std::sin(a)};
      bool inside = false;
      for (std::size_t j = 0; j < circles.size() && !inside; ++j) {
        if (j == i) continue;
        double d = std::hypot(p.x - circles[j].x, p.y - circles[j].y);
        inside = d < circles[j].r * (1 - 1e-12);
      }
      if (!inside) out.push_back(p);
    }
  }
  return out;
}

double clump_hausdorff(const std::vector<Point>& ring, const std::vector<Circle>& circles, double spacing,
                       double* protrusion, WorkMeter* meter) {
  std::vector<Point> a = sample_ring(ring, spacing);
  std::vector<Point> b = sample_union_boundary(circles, spacing * 0.5, meter);
  if (meter)
    meter->charge(static_cast<double>(b.size()) * static_cast<double>(a.size() + 2 * ring.size()), "the Hausdorff distance");
  double h = 0.0, out = 0.0;
  // Outline -> clump boundary: nearest sampled boundary point (error <= spacing^2 / (8 r)).
  for (const Point& p : a) {
    double best = std::numeric_limits<double>::infinity();
    for (const Point& q : b) best = std::min(best, (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y));
    h = std::max(h, std::sqrt(best));
  }
  // Clump boundary -> outline: exact distance to the polyline.
  for (const Point& q : b) {
    double d = distance_to_ring(ring, q);
    h = std::max(h, d);
    if (!point_in_ring(ring, q)) out = std::max(out, d);
  }
  if (protrusion) *protrusion = out;
  return h;
}

std::vector<Point> clump_boundary_ring(const std::vector<Circle>& circles, double deq) {
  auto rings = disc_union_outline(circles, 1e-3 * deq);
  std::vector<Point> best;
  double best_area = 0;
  for (const auto& r : rings) {
    std::vector<Point> ring;
    for (const auto& [x, y] : r) ring.push_back({x, y});
    double ar = signed_area(ring);
    if (ar > best_area) {
      best_area = ar;
      best = ring;
    }
  }
  return best;
}

ShapeDescriptors descriptors_of(const ShapeMetrics& m) { return {m.roundness, m.angularity, m.convexity}; }

double descriptor_error(const ShapeDescriptors& o, const ShapeDescriptors& c) {
  auto rel = [](double a, double b) { return std::abs(b - a) / std::max(std::abs(a), 1e-12); };
  return std::max({rel(o.roundness, c.roundness), rel(o.angularity, c.angularity), rel(o.convexity, c.convexity)});
}

}  // namespace clump2d
