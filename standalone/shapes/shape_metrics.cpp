#include "shapes/shape_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace clump2d {

double min_rect_elongation(const std::vector<Point>& ring) {
  std::vector<Point> hull = convex_hull(ring);
  double best_area = std::numeric_limits<double>::infinity(), best_e = 1.0;
  for (std::size_t i = 0, n = hull.size(); i < n; ++i) {
    const Point& a = hull[i];
    const Point& b = hull[(i + 1) % n];
    double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len == 0) continue;
    double ux = (b.x - a.x) / len, uy = (b.y - a.y) / len;
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    for (const Point& p : hull) {
      double u = p.x * ux + p.y * uy, v = -p.x * uy + p.y * ux;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
    double w = umax - umin, h = vmax - vmin;
    if (w * h < best_area) {
      best_area = w * h;
      best_e = std::max(w, h) / std::min(w, h);
    }
  }
  return best_e;
}

double feret_elongation(const std::vector<Point>& ring) {
  std::vector<Point> hull = convex_hull(ring);
  double dmax = 0.0, wmin = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i)
    for (std::size_t j = i + 1; j < hull.size(); ++j)
      dmax = std::max(dmax, std::hypot(hull[j].x - hull[i].x, hull[j].y - hull[i].y));
  // The minimum caliper width is attained with one caliper flush with a hull edge.
  for (std::size_t i = 0, n = hull.size(); i < n; ++i) {
    const Point& a = hull[i];
    const Point& b = hull[(i + 1) % n];
    double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len == 0) continue;
    double w = 0.0;
    for (const Point& p : hull) w = std::max(w, std::abs((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)) / len);
    wmin = std::min(wmin, w);
  }
  return wmin > 0 ? dmax / wmin : 1.0;
}

double max_inscribed_radius(const std::vector<Point>& ring, Point* centre) {
  const Bounds box = bounds_of(ring);
  const double xmin = box.xmin, xmax = box.xmax, ymin = box.ymin, ymax = box.ymax;
  const int n = 40;
  double hx = (xmax - xmin) / n, hy = (ymax - ymin) / n;
  Point best{};
  double best_d = -1;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      Point p{xmin + i * hx, ymin + j * hy};
      if (!point_in_ring(ring, p)) continue;
      double d = distance_to_ring(ring, p);
      if (d > best_d) {
        best_d = d;
        best = p;
      }
    }
  // Pattern search: the distance function is concave-ish near its maximum for compact grains.
  double step = std::max(hx, hy);
  while (step > 1e-6 * (xmax - xmin)) {
    bool moved = false;
    for (int k = 0; k < 8; ++k) {
      double a = k * std::numbers::pi / 4;
      Point p{best.x + step * std::cos(a), best.y + step * std::sin(a)};
      if (!point_in_ring(ring, p)) continue;
      double d = distance_to_ring(ring, p);
      if (d > best_d) {
        best_d = d;
        best = p;
        moved = true;
      }
    }
    if (!moved) step *= 0.5;
  }
  if (centre) *centre = best;
  return std::max(best_d, 0.0);
}

namespace {

constexpr double kMinCornerTurn = 20.0 * std::numbers::pi / 180.0;  // radians

// Signed radius of curvature of the circle through a, b, c (positive when turning left, i.e.
// convex on a counter-clockwise ring); infinity for collinear points.
double three_point_radius(Point a, Point b, Point c) {
  double ab = std::hypot(b.x - a.x, b.y - a.y), bc = std::hypot(c.x - b.x, c.y - b.y),
         ca = std::hypot(a.x - c.x, a.y - c.y);
  double cross = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (std::abs(cross) < 1e-15 * ab * bc) return std::numeric_limits<double>::infinity();
  return ab * bc * ca / (2.0 * cross);
}

// Algebraic (Kasa) least-squares circle fit; returns the radius.
double kasa_radius(const std::vector<Point>& pts) {
  double mx = 0, my = 0;
  for (const Point& p : pts) {
    mx += p.x;
    my += p.y;
  }
  mx /= static_cast<double>(pts.size());
  my /= static_cast<double>(pts.size());
  double suu = 0, svv = 0, suv = 0, suuu = 0, svvv = 0, suvv = 0, svuu = 0;
  for (const Point& p : pts) {
    double u = p.x - mx, v = p.y - my;
    suu += u * u;
    svv += v * v;
    suv += u * v;
    suuu += u * u * u;
    svvv += v * v * v;
    suvv += u * v * v;
    svuu += v * u * u;
  }
  double det = suu * svv - suv * suv;
  if (std::abs(det) < 1e-30) return std::numeric_limits<double>::infinity();
  double b1 = 0.5 * (suuu + suvv), b2 = 0.5 * (svvv + svuu);
  double uc = (b1 * svv - b2 * suv) / det, vc = (suu * b2 - suv * b1) / det;
  return std::sqrt(uc * uc + vc * vc + (suu + svv) / static_cast<double>(pts.size()));
}

}  // namespace

namespace {

// The boundary as the corner detection sees it: n equally spaced samples, smoothed, with the
// three-point radius of curvature through the window and the turn at each sample.
struct SmoothedBoundary {
  int n = 0, k = 0;
  std::vector<Point> raw, p;
  std::vector<double> rho, turn;
  double energy = 0.0;  // integral of kappa^2 ds (1/length)
};

SmoothedBoundary smoothed_boundary(const std::vector<Point>& ring, double perimeter_length, double window_fraction) {
  SmoothedBoundary b;
  const int n = 600;
  b.n = n;
  b.raw = resample_ring(ring, n);
  const int k = std::max(1, static_cast<int>(std::lround(window_fraction * n)));
  b.k = k;
  // Moving-average smoothing over half the window (the LOESS step of Zheng & Hryciw): removes the
  // cusps between a clump's circles and the pixel-scale noise of digitised outlines, so that
  // only features larger than the window count as corners.
  const int ks = std::max(1, k / 2);
  b.p.resize(n);
  for (int i = 0; i < n; ++i) {
    double sx = 0, sy = 0;
    for (int t = -ks; t <= ks; ++t) {
      sx += b.raw[(i + t + n) % n].x;
      sy += b.raw[(i + t + n) % n].y;
    }
    b.p[i] = {sx / (2 * ks + 1), sy / (2 * ks + 1)};
  }
  b.rho.resize(n);
  b.turn.resize(n);
  const double ds = perimeter_length / n;
  const std::vector<Point>& p = b.p;
  for (int i = 0; i < n; ++i) {
    b.rho[i] = three_point_radius(p[(i - k + n) % n], p[i], p[(i + k) % n]);
    double kappa = std::isfinite(b.rho[i]) ? 1.0 / b.rho[i] : 0.0;
    b.energy += kappa * kappa * ds;
    const Point& a = p[(i + n - 1) % n];
    const Point& bb = p[i];
    const Point& c = p[(i + 1) % n];
    b.turn[i] = std::atan2((bb.x - a.x) * (c.y - bb.y) - (bb.y - a.y) * (c.x - bb.x),
                           (bb.x - a.x) * (c.x - bb.x) + (bb.y - a.y) * (c.y - bb.y));
  }
  return b;
}

// Unit tangent of the smoothed boundary at sample i (central difference).
Point tangent_at(const SmoothedBoundary& b, int i) {
  const Point& a = b.p[(i - 1 + b.n) % b.n];
  const Point& c = b.p[(i + 1) % b.n];
  double dx = c.x - a.x, dy = c.y - a.y, l = std::hypot(dx, dy);
  return l > 0 ? Point{dx / l, dy / l} : Point{1.0, 0.0};
}

// Corner detection after Zheng & Hryciw (2015): a corner is a convex stretch of boundary whose
// radius of curvature, seen through a fixed smoothing window, is smaller than the largest
// inscribed circle; each corner's radius is a circle fitted to that stretch (capped at the
// inscribed radius). A disc (the whole boundary tighter than the inscribed circle) has none.
std::vector<Corner> corners_of(const SmoothedBoundary& b, double rins, bool* whole_boundary) {
  const int n = b.n, k = b.k;
  std::vector<Corner> out;
  std::vector<char> corner(n);
  for (int i = 0; i < n; ++i) corner[i] = b.rho[i] > 0 && b.rho[i] < rins;
  int first_gap = -1;
  for (int i = 0; i < n; ++i)
    if (!corner[i]) {
      first_gap = i;
      break;
    }
  *whole_boundary = first_gap < 0;
  if (first_gap < 0) return out;
  for (int s = 1; s <= n; ++s) {
    int i = (first_gap + s) % n;
    if (!corner[i]) continue;
    std::vector<Point> run;
    int j = i;
    int len = 0;
    double turning = 0.0;
    while (corner[j] && len < n) {
      run.push_back(b.p[j]);
      turning += b.turn[j];
      j = (j + 1) % n;
      ++len;
    }
    s += len;
    // A convex stretch that turns the boundary by less than min_turn is a bump on a side (for a
    // clump: an exposed arc of a large circle between two cusps), not a corner.
    if (turning < kMinCornerTurn) continue;
    Corner c;
    c.first = i;
    c.last = (i + len - 1) % n;
    c.turning = turning;
    // A stretch shorter than the window is one sharp vertex: the fit sees the window around it.
    if (run.size() < 3) {
      run.clear();
      for (int t = -k; t <= k; ++t) run.push_back(b.p[(i + t + n) % n]);
    }
    c.radius = std::min(kasa_radius(run), rins);
    // Inward direction: the bisector of the inward normals at the stretch's ends (counter-clockwise
    // ring: inward normal of tangent (tx, ty) is (-ty, tx)).
    Point t0 = tangent_at(b, (c.first - k / 2 + n) % n), t1 = tangent_at(b, (c.last + k / 2) % n);
    double nx = -t0.y - t1.y, ny = t0.x + t1.x, nl = std::hypot(nx, ny);
    c.inward = nl > 0 ? Point{nx / nl, ny / nl} : Point{-t0.y, t0.x};
    out.push_back(c);
  }
  return out;
}

}  // namespace

std::vector<Corner> find_corners(const std::vector<Point>& ring_in, double window_fraction) {
  std::vector<Point> ring = ring_in;
  if (signed_area(ring) < 0) std::reverse(ring.begin(), ring.end());
  SmoothedBoundary b = smoothed_boundary(ring, perimeter(ring), window_fraction);
  bool whole = false;
  std::vector<Corner> corners = corners_of(b, max_inscribed_radius(ring), &whole);
  // The apex of each corner on the outline itself (not the smoothed curve): the vertex or raw
  // sample of the stretch (widened by the window) that lies furthest out along -inward.
  const double total = perimeter(ring), step = total / b.n;
  std::vector<double> arc(ring.size(), 0.0);
  for (std::size_t i = 1; i < ring.size(); ++i)
    arc[i] = arc[i - 1] + std::hypot(ring[i].x - ring[i - 1].x, ring[i].y - ring[i - 1].y);
  for (Corner& c : corners) {
    const int lo = c.first - b.k, len = (c.last - c.first + b.n) % b.n + 2 * b.k;
    auto in_stretch = [&](double sample) {
      double d = std::fmod(sample - lo + 2.0 * b.n, static_cast<double>(b.n));
      return d <= len;
    };
    double best = -std::numeric_limits<double>::infinity();
    int best_vertex = -1;  // >= 0: the apex is this outline vertex; else a sample inside an edge
    int best_edge = -1;
    auto consider = [&](const Point& q, int vertex, int edge) {
      double h = -(q.x * c.inward.x + q.y * c.inward.y);
      if (h > best) {
        best = h;
        c.apex = q;
        best_vertex = vertex;
        best_edge = edge;
      }
    };
    const std::size_t nv = ring.size();
    auto edge_of_sample = [&](int sample) {  // the edge a resampled point lies on
      double sarc = sample * step;
      std::size_t e = static_cast<std::size_t>(std::upper_bound(arc.begin(), arc.end(), sarc) - arc.begin());
      return static_cast<int>((e + nv - 1) % nv);
    };
    for (int t = 0; t <= len; ++t) {
      int sample = (lo + t + 2 * b.n) % b.n;
      consider(b.raw[sample], -1, edge_of_sample(sample));
    }
    for (std::size_t v = 0; v < nv; ++v)
      if (in_stretch(arc[v] / step)) consider(ring[v], static_cast<int>(v), -1);
    // The exact inward direction at the apex: the bisector of the two edges at a vertex (the
    // corner's bisector for a sharp polygon corner, the arc's normal on a polygonised arc), or the
    // edge's inward normal.
    auto edge_normal = [&](std::size_t e) {
      const Point& a = ring[e];
      const Point& q = ring[(e + 1) % nv];
      double dx = q.x - a.x, dy = q.y - a.y, l = std::hypot(dx, dy);
      return l > 0 ? Point{-dy / l, dx / l} : c.inward;
    };
    Point nrm = c.inward;
    if (best_vertex >= 0) {
      Point n0 = edge_normal((static_cast<std::size_t>(best_vertex) + nv - 1) % nv);
      Point n1 = edge_normal(static_cast<std::size_t>(best_vertex));
      double x = n0.x + n1.x, y = n0.y + n1.y, l = std::hypot(x, y);
      if (l > 1e-9) nrm = {x / l, y / l};
    } else if (best_edge >= 0) {
      nrm = edge_normal(static_cast<std::size_t>(best_edge));
    }
    c.inward = nrm;
  }
  return corners;
}

ShapeMetrics measure_shape(const std::vector<Point>& ring_in, double window_fraction) {
  ShapeMetrics m;
  std::vector<Point> ring = ring_in;
  if (signed_area(ring) < 0) std::reverse(ring.begin(), ring.end());
  m.area = signed_area(ring);
  m.equivalent_diameter = equivalent_diameter(m.area);
  m.perimeter = perimeter(ring);
  m.elongation = feret_elongation(ring);
  m.rect_elongation = min_rect_elongation(ring);
  double hull_area = signed_area(convex_hull(ring));
  m.convexity = hull_area > 0 ? m.area / hull_area : 1.0;
  m.inscribed_radius = max_inscribed_radius(ring);

  SmoothedBoundary b = smoothed_boundary(ring, m.perimeter, window_fraction);
  m.angularity = m.perimeter * b.energy / (4.0 * std::numbers::pi * std::numbers::pi);
  const double rins = m.inscribed_radius;
  bool whole = false;
  std::vector<Corner> corners = corners_of(b, rins, &whole);
  if (whole) {  // the whole boundary is tighter than the inscribed circle: a disc
    m.roundness = 1.0;
    m.corners = 0;
    return m;
  }
  double sum = 0.0;
  for (const Corner& c : corners) sum += c.radius;
  m.corners = static_cast<int>(corners.size());
  m.roundness = m.corners > 0 ? sum / (m.corners * rins) : 1.0;
  return m;
}

}  // namespace clump2d
