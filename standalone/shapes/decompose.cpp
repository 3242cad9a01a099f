#include "shapes/decompose.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>
#include <stdexcept>
#include <tuple>

namespace clump2d {

std::vector<Point> sample_union_boundary(const std::vector<Circle>& circles, double spacing) {
  std::vector<Point> out;
  for (std::size_t i = 0; i < circles.size(); ++i) {
    const Circle& c = circles[i];
    int m = std::max(16, static_cast<int>(std::ceil(2 * std::numbers::pi * c.r / spacing)));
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
                       double* protrusion) {
  std::vector<Point> a = sample_ring(ring, spacing);
  std::vector<Point> b = sample_union_boundary(circles, spacing * 0.5);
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

namespace {

struct Candidate {
  Point c;
  double r = 0.0;
  std::vector<int> covers;
};

// One greedy cover of the normalised outline (d_eq = 1) with coverage tolerance tc.
std::vector<Circle> greedy_cover(const std::vector<Candidate>& cands, const std::vector<Point>& targets, int max_circles) {
  const int nt = static_cast<int>(targets.size());
  std::vector<char> covered(nt, 0);
  std::vector<char> coverable(nt, 0);
  for (const Candidate& c : cands)
    for (int t : c.covers) coverable[t] = 1;
  int remaining = static_cast<int>(std::count(coverable.begin(), coverable.end(), 1));
  using Entry = std::tuple<int, double, int>;  // gain, radius, candidate
  std::priority_queue<Entry> heap;
  for (int i = 0; i < static_cast<int>(cands.size()); ++i)
    heap.emplace(static_cast<int>(cands[i].covers.size()), cands[i].r, i);
  std::vector<int> chosen;
  while (remaining > 0 && !heap.empty() && (max_circles <= 0 || static_cast<int>(chosen.size()) < max_circles)) {
    auto [gain, r, i] = heap.top();
    heap.pop();
    int fresh = 0;
    for (int t : cands[i].covers) fresh += !covered[t];
    if (fresh == 0) continue;
    if (fresh < gain) {  // stale: re-queue with the current gain (lazy greedy)
      heap.emplace(fresh, r, i);
      continue;
    }
    chosen.push_back(i);
    for (int t : cands[i].covers)
      if (!covered[t]) {
        covered[t] = 1;
        --remaining;
      }
  }
  // Prune circles whose every target is also covered by another chosen circle, smallest first.
  std::vector<int> count(nt, 0);
  for (int i : chosen)
    for (int t : cands[i].covers) ++count[t];
  std::vector<int> order = chosen;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return cands[a].r < cands[b].r; });
  std::vector<char> keep(cands.size(), 0);
  for (int i : chosen) keep[i] = 1;
  for (int i : order) {
    bool redundant = std::all_of(cands[i].covers.begin(), cands[i].covers.end(), [&](int t) { return count[t] >= 2; });
    if (!redundant) continue;
    keep[i] = 0;
    for (int t : cands[i].covers) --count[t];
  }
  std::vector<Circle> out;
  for (int i : chosen)
    if (keep[i]) out.push_back({cands[i].c.x, cands[i].c.y, cands[i].r});
  return out;
}

}  // namespace

Decomposition decompose_outline(const std::vector<Point>& ring_in, const DecompositionOptions& opt) {
  if (!(opt.tolerance > 0) || !(opt.min_radius > 0)) throw std::invalid_argument("decompose_outline: tolerance and min_radius must be > 0");
  std::vector<Point> ring = ring_in;
  if (signed_area(ring) < 0) std::reverse(ring.begin(), ring.end());
  const double area = signed_area(ring);
  const double deq = equivalent_diameter(area);
  const Point c0 = centroid(ring);
  // Work at unit equivalent diameter about the centroid: the result scales exactly.
  ring = transformed(ring, 1.0 / deq, 0.0, {-c0.x / deq, -c0.y / deq});
  const double tol = opt.tolerance, rmin = opt.min_radius;
  const double protrude = 0.5 * tol;

  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Point& p : ring) {
    xmin = std::min(xmin, p.x);
    xmax = std::max(xmax, p.x);
    ymin = std::min(ymin, p.y);
    ymax = std::max(ymax, p.y);
  }
  // Candidate centres: a grid, plus points on convex corners' bisectors (where the grid is coarse
  // compared with the small circles a corner needs).
  std::vector<Candidate> cands;
  auto add_candidate = [&](Point p) {
    if (!point_in_ring(ring, p)) return;
    double d = distance_to_ring(ring, p);
    if (d + protrude < rmin) return;
    cands.push_back({p, d + protrude, {}});
  };
  const double hc = std::min(0.5 * tol, 0.02);
  for (double x = xmin + 0.5 * hc; x < xmax; x += hc)
    for (double y = ymin + 0.5 * hc; y < ymax; y += hc) add_candidate({x, y});
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    const Point& a = ring[(i + n - 1) % n];
    const Point& b = ring[i];
    const Point& c = ring[(i + 1) % n];
    double e1x = a.x - b.x, e1y = a.y - b.y, e2x = c.x - b.x, e2y = c.y - b.y;
    double l1 = std::hypot(e1x, e1y), l2 = std::hypot(e2x, e2y);
    if (l1 == 0 || l2 == 0) continue;
    double cross = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
    if (cross <= 0) continue;  // reflex or straight
    double bx = e1x / l1 + e2x / l2, by = e1y / l1 + e2y / l2, bl = std::hypot(bx, by);
    if (bl < 1e-9) continue;
    double half = 0.5 * std::acos(std::clamp((e1x * e2x + e1y * e2y) / (l1 * l2), -1.0, 1.0));
    if (half > 0.45 * std::numbers::pi) continue;  // nearly flat: the grid handles it
    for (double r = std::max(rmin - protrude, 1e-3); r < 0.5; r *= 1.15) {
      double s = r / std::sin(half);
      add_candidate({b.x + s * bx / bl, b.y + s * by / bl});
    }
  }
  if (cands.empty()) throw std::runtime_error("decompose_outline: no circle of the minimum radius fits inside the outline");

  std::vector<Point> boundary = sample_ring(ring, tol / 3);
  std::vector<Point> interior;
  const double hi = 0.04;
  for (double x = xmin + 0.5 * hi; x < xmax; x += hi)
    for (double y = ymin + 0.5 * hi; y < ymax; y += hi)
      if (point_in_ring(ring, {x, y}) && distance_to_ring(ring, {x, y}) > tol) interior.push_back({x, y});
  std::vector<Point> targets = boundary;
  targets.insert(targets.end(), interior.begin(), interior.end());
  const int nb = static_cast<int>(boundary.size());

  Decomposition best;
  double best_h = std::numeric_limits<double>::infinity();
  double tc = 0.8 * tol;
  for (int round = 0; round < 5; ++round) {
    for (Candidate& cd : cands) {
      cd.covers.clear();
      for (int t = 0; t < static_cast<int>(targets.size()); ++t) {
        double d = std::hypot(targets[t].x - cd.c.x, targets[t].y - cd.c.y);
        if (d <= cd.r + (t < nb ? tc : 0.0)) cd.covers.push_back(t);
      }
    }
    std::vector<Circle> circles = greedy_cover(cands, targets, opt.max_circles);
    double out = 0.0;
    double h = clump_hausdorff(ring, circles, tol / 10, &out);
    bool better = h < best_h - 1e-9 || (std::abs(h - best_h) <= 1e-9 && circles.size() < best.circles.size());
    if (best.circles.empty() || better) {
      best_h = h;
      best.circles = circles;
      best.report.hausdorff = h;
      best.report.protrusion = out;
    }
    if (best_h <= tol || opt.max_circles > 0) break;
    tc *= 0.7;
  }

  DecompositionReport& rep = best.report;
  rep.circles = static_cast<int>(best.circles.size());
  rep.tolerance_met = rep.hausdorff <= tol;
  rep.min_radius = 1e300;
  rep.max_radius = 0.0;
  for (const Circle& c : best.circles) {
    rep.min_radius = std::min(rep.min_radius, c.r);
    rep.max_radius = std::max(rep.max_radius, c.r);
  }
  rep.area_ratio = disc_union_properties(best.circles).area;  // the normalised outline has area pi/4
  rep.area_ratio /= std::numbers::pi / 4.0;
  for (Circle& c : best.circles) {
    c.x = c0.x + c.x * deq;
    c.y = c0.y + c.y * deq;
    c.r *= deq;
  }
  return best;
}

}  // namespace clump2d
