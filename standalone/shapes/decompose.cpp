#include "shapes/decompose.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <queue>
#include <stdexcept>
#include <string>
#include <tuple>

namespace clump2d {

namespace {

struct Candidate {
  Point c;
  double r = 0.0;
  std::vector<int> covers;
  double clearance = 0.0;  // distance from c to the outline (r - clearance is the protrusion)
};

// One greedy cover of the normalised outline (d_eq = 1) with coverage tolerance tc.
// The first `forced` candidates are taken before the greedy choice and never pruned.
std::vector<Circle> greedy_cover(const std::vector<Candidate>& cands, const std::vector<Point>& targets, int max_circles,
                                 WorkMeter& meter, int forced = 0) {
  const int nt = static_cast<int>(targets.size());
  double listed = 0.0;
  for (const Candidate& c : cands) listed += static_cast<double>(c.covers.size());
  meter.charge(3.0 * listed, "the greedy cover");
  std::vector<char> covered(nt, 0);
  std::vector<char> coverable(nt, 0);
  for (const Candidate& c : cands)
    for (int t : c.covers) coverable[t] = 1;
  int remaining = static_cast<int>(std::count(coverable.begin(), coverable.end(), 1));
  std::vector<int> chosen;
  for (int i = 0; i < forced; ++i) {
    chosen.push_back(i);
    for (int t : cands[i].covers)
      if (!covered[t]) {
        covered[t] = 1;
        --remaining;
      }
  }
  using Entry = std::tuple<int, double, int>;  // gain, radius, candidate
  std::priority_queue<Entry> heap;
  for (int i = forced; i < static_cast<int>(cands.size()); ++i)
    heap.emplace(static_cast<int>(cands[i].covers.size()), cands[i].r, i);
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
    if (i < forced) continue;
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

// Computes which targets each candidate covers (boundary targets within tc of the disc). The
// targets are binned in square cells, so that a candidate looks only at the cells its disc (plus
// tc) reaches, not at every target. A list's order is the bins' (the cover uses it as a set).
void compute_covers(std::vector<Candidate>& cands, const std::vector<Point>& targets, int nb, double tc, WorkMeter& meter) {
  const Bounds box = bounds_of(targets);
  const double xmin = box.xmin, ymin = box.ymin, xmax = box.xmax, ymax = box.ymax;
  const double cell = 0.05;  // unit d_eq: a few interior targets (0.04 apart) per cell
  const int nx = std::max(1, static_cast<int>((xmax - xmin) / cell) + 1), ny = std::max(1, static_cast<int>((ymax - ymin) / cell) + 1);
  std::vector<std::vector<int>> bins(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  auto bin_of = [&](double v, double lo, int n) { return std::clamp(static_cast<int>((v - lo) / cell), 0, n - 1); };
  for (int t = 0; t < static_cast<int>(targets.size()); ++t)
    bins[static_cast<std::size_t>(bin_of(targets[t].y, ymin, ny)) * static_cast<std::size_t>(nx) +
         static_cast<std::size_t>(bin_of(targets[t].x, xmin, nx))].push_back(t);
  for (Candidate& cd : cands) {
    cd.covers.clear();
    const double reach = cd.r + tc;
    const int i0 = bin_of(cd.c.x - reach, xmin, nx), i1 = bin_of(cd.c.x + reach, xmin, nx);
    const int j0 = bin_of(cd.c.y - reach, ymin, ny), j1 = bin_of(cd.c.y + reach, ymin, ny);
    double looked = 1.0;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const std::vector<int>& bin = bins[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i)];
        looked += static_cast<double>(bin.size());
        for (int t : bin) {
          // hypot decides (as it always did); the squared distance only skips the clear cases.
          const double dx = targets[t].x - cd.c.x, dy = targets[t].y - cd.c.y, d2 = dx * dx + dy * dy;
          const double limit = cd.r + (t < nb ? tc : 0.0);
          if (d2 > limit * limit * (1.0 + 1e-9)) continue;
          if (d2 < limit * limit * (1.0 - 1e-9) || std::hypot(dx, dy) <= limit) cd.covers.push_back(t);
        }
      }
    meter.charge(looked, "the coverage of the targets");
  }
}

// The corner's own radius of curvature: the largest circle tangent to the outline at the apex
// (centre apex + r inward) that stays inside it. 0 for a sharp polygon vertex; the rounding
// radius for a corner made by opening with a disc.
double corner_radius_of_curvature(const std::vector<Point>& ring, const Corner& c, double cap) {
  auto inside = [&](double r) {
    Point q{c.apex.x + r * c.inward.x, c.apex.y + r * c.inward.y};
    // 0.2 % slack: the apex of a polygonised arc is a vertex, whose neighbouring edges lean by
    // half the arc's angular step (1.25 deg at 144 points per circle: cos = 0.99976); a polygon
    // vertex passes only if its interior angle exceeds 173 deg, i.e. it is no corner.
    return point_in_ring(ring, q) && distance_to_ring(ring, q) >= 0.998 * r;
  };
  if (inside(cap)) return cap;
  double lo = 0.0, hi = cap;
  for (int it = 0; it < 40; ++it) {
    double mid = 0.5 * (lo + hi);
    (inside(mid) ? lo : hi) = mid;
  }
  return lo;
}

// A circle of radius r inside the outline as deep into the corner as it fits: centre on the
// inward bisector from the apex, the smallest distance s at which the circle clears the outline.
// Returns false when no such circle fits along the bisector.
bool corner_circle(const std::vector<Point>& ring, const Corner& c, double r, Circle* out) {
  auto clearance = [&](double s) {
    Point q{c.apex.x + s * c.inward.x, c.apex.y + s * c.inward.y};
    return point_in_ring(ring, q) ? distance_to_ring(ring, q) - r : -1.0;
  };
  double step = 0.02 * r, s = r, prev = s;
  while (clearance(s) < -1e-9 * r) {
    prev = s;
    s += step;
    if (s > 2.0) return false;  // beyond the grain (unit d_eq)
  }
  double lo = prev, hi = s;
  if (clearance(lo) < -1e-9 * r)
    for (int it = 0; it < 40; ++it) {
      double mid = 0.5 * (lo + hi);
      (clearance(mid) < -1e-9 * r ? lo : hi) = mid;
    }
  *out = {c.apex.x + hi * c.inward.x, c.apex.y + hi * c.inward.y, r};
  return true;
}

// The corners method's circles at the outline's corners, each of the corner's radius of curvature.
std::vector<Candidate> corner_candidates(const std::vector<Point>& ring, const ShapeMetrics& mo, double rmin,
                                         WorkMeter& meter) {
  std::vector<Candidate> forced;
  for (const Corner& c : find_corners(ring)) {
    // Up to 41 inside tests for the radius and 140 clearances for the circle, each 2 per edge.
    meter.charge(2.0 * 181.0 * static_cast<double>(ring.size()), "the corner circles");
    double rho = corner_radius_of_curvature(ring, c, mo.inscribed_radius);
    double r = std::clamp(rho, rmin, mo.inscribed_radius);
    Circle circle;
    bool placed = corner_circle(ring, c, r, &circle);
    if (!placed && r > rmin) placed = corner_circle(ring, c, rmin, &circle);
    if (std::getenv("CLUMP2D_DEBUG_DECOMPOSE"))
      std::fprintf(stderr, "corner apex (%.4f, %.4f) inward (%.3f, %.3f) turn %.1f deg fit %.4f rho %.4f placed %d\n",
                   c.apex.x, c.apex.y, c.inward.x, c.inward.y, c.turning * 180 / std::numbers::pi, c.radius, rho, placed);
    if (!placed) continue;
    forced.push_back({{circle.x, circle.y}, circle.r, {}, circle.r});
  }
  return forced;
}

// A clump of the corners method, judged against the outline's descriptors and the Hausdorff bound.
struct Trial {
  double h = 0.0, out = 0.0, err = 0.0;
  ShapeDescriptors clump;
  bool met = false;
};

// Drops every fill circle (index >= nf) whose removal keeps trial.met, smallest first: the cover
// overshoots (its tolerance steps by 20 %). Corner circles stay.
template <class Evaluate>
void prune_fill_circles(std::vector<Circle>& circles, int nf, Trial& best_trial, Evaluate&& evaluate) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < circles.size(); ++i)
    if (i >= static_cast<std::size_t>(nf)) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return circles[a].r < circles[b].r; });
  std::vector<char> keep(circles.size(), 1);
  for (std::size_t i : order) {
    keep[i] = 0;
    std::vector<Circle> trial;
    for (std::size_t j = 0; j < circles.size(); ++j)
      if (keep[j]) trial.push_back(circles[j]);
    Trial t = evaluate(trial);
    if (t.met) best_trial = t;
    else keep[i] = 1;
  }
  std::vector<Circle> kept;
  for (std::size_t j = 0; j < circles.size(); ++j)
    if (keep[j]) kept.push_back(circles[j]);
  circles = kept;
}

// The corners method (decompose.hpp): corner circles first, then the greedy fill, tightened until
// the descriptors and the Hausdorff bound hold or the budget is spent.
Decomposition corner_cover(const std::vector<Point>& ring, const ShapeMetrics& mo, std::vector<Candidate> cands,
                           const std::vector<Point>& targets, int nb, const DecompositionOptions& opt, WorkMeter& meter) {
  const double tol = opt.tolerance, rmin = opt.min_radius;
  const std::vector<Candidate> forced = corner_candidates(ring, mo, rmin, meter);
  if (opt.max_circles > 0 && opt.max_circles <= static_cast<int>(forced.size()))
    throw std::invalid_argument("decompose_outline: a circle budget of " + std::to_string(opt.max_circles) +
                                " does not exceed the outline's " + std::to_string(forced.size()) + " corners");
  const int nf = static_cast<int>(forced.size());
  cands.insert(cands.begin(), forced.begin(), forced.end());

  const ShapeDescriptors outline = descriptors_of(mo);
  auto evaluate = [&](const std::vector<Circle>& circles) {
    Trial t;
    t.h = clump_hausdorff(ring, circles, tol / 10, &t.out, &meter);
    meter.charge(static_cast<double>(circles.size() * circles.size()), "the clump's descriptors");
    t.clump = descriptors_of(measure_shape(clump_boundary_ring(circles, 1.0)));
    t.err = descriptor_error(outline, t.clump);
    t.met = t.err <= opt.descriptor_tolerance && t.h <= tol;
    return t;
  };
  Decomposition best;
  Trial best_trial;
  double best_score = std::numeric_limits<double>::infinity();
  double tc = 0.8 * tol;
  for (int round = 0; round < 16; ++round) {
    // The fill's circles poke out by at most half the coverage tolerance: a circle that pokes
    // out by the full Hausdorff bound bulges each side into an arc of about the inscribed radius,
    // which the roundness method counts as part of the neighbouring corners.
    const double protrude = 0.5 * tc;
    for (std::size_t i = static_cast<std::size_t>(nf); i < cands.size(); ++i)
      cands[i].r = cands[i].clearance + protrude;
    compute_covers(cands, targets, nb, tc, meter);
    for (Candidate& cd : cands)
      if (cd.r < rmin) cd.covers.clear();  // below the minimum radius: never chosen
    std::vector<Circle> circles = greedy_cover(cands, targets, opt.max_circles, meter, nf);
    const Trial t = evaluate(circles);
    if (std::getenv("CLUMP2D_DEBUG_DECOMPOSE"))
      std::fprintf(stderr, "round %d tc %.5f circles %zu H %.4f R %.3f/%.3f A %.2f/%.2f C %.3f/%.3f\n", round, tc,
                   circles.size(), t.h, t.clump.roundness, outline.roundness, t.clump.angularity, outline.angularity,
                   t.clump.convexity, outline.convexity);
    // Score: a decomposition that meets everything beats one that does not; among those that do
    // not, the smaller largest violation (relative to its tolerance) wins.
    const double score = t.met ? static_cast<double>(circles.size()) - 1e9
                               : std::max(t.err / opt.descriptor_tolerance, t.h / tol);
    if (best.circles.empty() || score < best_score) {
      best_score = score;
      best.circles = circles;
      best_trial = t;
    }
    if (t.met || (opt.max_circles > 0 && static_cast<int>(circles.size()) >= opt.max_circles)) break;
    tc *= 0.8;
  }
  if (best_trial.met) prune_fill_circles(best.circles, nf, best_trial, evaluate);
  best.report.hausdorff = best_trial.h;
  best.report.protrusion = best_trial.out;
  best.report.outline = outline;
  best.report.clump = best_trial.clump;
  best.report.corner_circles = nf;
  return best;
}

// Candidate centres on the normalised ring: a grid, plus points on convex corners' bisectors (where
// the grid is coarse compared with the small circles a corner needs).
std::vector<Candidate> candidate_circles(const std::vector<Point>& ring, const Bounds& box, double tol, double rmin,
                                         WorkMeter& meter) {
  const double protrude = 0.5 * tol;
  const double per_point = 2.0 * static_cast<double>(ring.size());  // inside test + distance
  std::vector<Candidate> cands;
  auto add_candidate = [&](Point p) {
    meter.charge(per_point, "the candidate circles");
    if (!point_in_ring(ring, p)) return;
    double d = distance_to_ring(ring, p);
    if (d + protrude < rmin) return;
    cands.push_back({p, d + protrude, {}, d});
  };
  const double hc = std::min(0.5 * tol, 0.02);
  for (double x = box.xmin + 0.5 * hc; x < box.xmax; x += hc)
    for (double y = box.ymin + 0.5 * hc; y < box.ymax; y += hc) add_candidate({x, y});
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
  return cands;
}

// The greedy method: the cover at a coverage tolerance tightened until the Hausdorff bound holds.
Decomposition greedy_method(const std::vector<Point>& ring, std::vector<Candidate>& cands, const std::vector<Point>& targets,
                            int nb, double tol, const DecompositionOptions& opt, WorkMeter& meter) {
  Decomposition best;
  double best_h = std::numeric_limits<double>::infinity();
  double tc = 0.8 * tol;
  for (int round = 0; round < 5; ++round) {
    compute_covers(cands, targets, nb, tc, meter);
    std::vector<Circle> circles = greedy_cover(cands, targets, opt.max_circles, meter);
    double out = 0.0;
    double h = clump_hausdorff(ring, circles, tol / 10, &out, &meter);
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
  return best;
}

// The decomposition of the normalised ring (unit d_eq about its centroid) at tolerance tol.
Decomposition decompose_unit(const std::vector<Point>& ring, double tol, const DecompositionOptions& opt, WorkMeter& meter) {
  const double rmin = opt.min_radius;
  const Bounds box = bounds_of(ring);
  std::vector<Candidate> cands = candidate_circles(ring, box, tol, rmin, meter);
  if (cands.empty()) throw std::runtime_error("decompose_outline: no circle of the minimum radius fits inside the outline");

  std::vector<Point> boundary = sample_ring(ring, tol / 3);
  std::vector<Point> interior;
  const double hi = 0.04;
  for (double x = box.xmin + 0.5 * hi; x < box.xmax; x += hi)
    for (double y = box.ymin + 0.5 * hi; y < box.ymax; y += hi) {
      meter.charge(2.0 * static_cast<double>(ring.size()), "the interior targets");
      if (point_in_ring(ring, {x, y}) && distance_to_ring(ring, {x, y}) > tol) interior.push_back({x, y});
    }
  std::vector<Point> targets = boundary;
  targets.insert(targets.end(), interior.begin(), interior.end());
  const int nb = static_cast<int>(boundary.size());

  const ShapeMetrics outline_metrics = measure_shape(ring);
  if (opt.method == "corners") {
    DecompositionOptions at = opt;
    at.tolerance = tol;
    return corner_cover(ring, outline_metrics, cands, targets, nb, at, meter);
  }
  Decomposition best = greedy_method(ring, cands, targets, nb, tol, opt, meter);
  best.report.outline = descriptors_of(outline_metrics);
  best.report.clump = descriptors_of(measure_shape(clump_boundary_ring(best.circles, 1.0)));
  return best;
}

}  // namespace

namespace {

// The ring decompose_outline works on: counter-clockwise, at unit equivalent diameter about its
// centroid (the result scales exactly), simplified when densely sampled (decompose_cost.hpp), with
// the tolerance left for the decomposition and the simplification's deviation.
struct UnitRing {
  std::vector<Point> ring;
  double deq = 0.0, tolerance = 0.0, simplified_by = 0.0;
  Point centroid;
};

UnitRing unit_ring(const std::vector<Point>& ring_in, const DecompositionOptions& opt) {
  if (!(opt.tolerance > 0) || !(opt.min_radius > 0)) throw std::invalid_argument("decompose_outline: tolerance and min_radius must be > 0");
  if (opt.method != "greedy" && opt.method != "corners")
    throw std::invalid_argument("decompose_outline: method must be greedy or corners, not '" + opt.method + "'");
  UnitRing u;
  std::vector<Point> ring = ring_in;
  if (signed_area(ring) < 0) std::reverse(ring.begin(), ring.end());
  u.deq = equivalent_diameter(signed_area(ring));
  u.centroid = centroid(ring);
  u.ring = transformed(ring, 1.0 / u.deq, 0.0, {-u.centroid.x / u.deq, -u.centroid.y / u.deq});
  u.tolerance = opt.tolerance;
  if (u.ring.size() > kSimplifyAboveVertices) {
    u.ring = simplify_ring(u.ring, kSimplifyFractionOfFidelity * opt.tolerance, &u.simplified_by);
    u.tolerance -= kSimplifyFractionOfFidelity * opt.tolerance;
  }
  return u;
}

}  // namespace

double decomposition_estimate(const std::vector<Point>& ring, const DecompositionOptions& opt) {
  const UnitRing u = unit_ring(ring, opt);
  return decomposition_work_estimate(u.ring, u.tolerance, opt.min_radius);
}

Decomposition decompose_outline(const std::vector<Point>& ring_in, const DecompositionOptions& opt) {
  const UnitRing u = unit_ring(ring_in, opt);
  const std::vector<Point>& ring = u.ring;
  const double tol = u.tolerance, deq = u.deq, simplified_by = u.simplified_by;
  const Point c0 = u.centroid;
  const std::size_t given_vertices = ring_in.size();
  const double estimate = decomposition_work_estimate(ring, tol, opt.min_radius);
  if (estimate > opt.work_budget)
    throw DecompositionCostError(
        decomposition_cost_reason(estimate, opt.work_budget, "", opt.tolerance, opt.min_radius, given_vertices));
  WorkMeter meter(opt.work_budget);
  Decomposition best;
  try {
    best = decompose_unit(ring, tol, opt, meter);
  } catch (const DecompositionCostError& e) {
    throw DecompositionCostError(
        decomposition_cost_reason(0.0, opt.work_budget, e.what(), opt.tolerance, opt.min_radius, given_vertices));
  }
  best.report.descriptor_error = descriptor_error(best.report.outline, best.report.clump);
  best.report.descriptors_met = best.report.descriptor_error <= opt.descriptor_tolerance;

  DecompositionReport& rep = best.report;
  rep.circles = static_cast<int>(best.circles.size());
  rep.hausdorff += simplified_by;  // a bound: H(clump, simplified) + H(simplified, outline)
  rep.tolerance_met = rep.hausdorff <= opt.tolerance;
  rep.work = meter.used();
  if (std::getenv("CLUMP2D_DEBUG_DECOMPOSE"))
    std::fprintf(stderr, "vertices %zu -> %zu, work estimated %.3g, spent %.3g\n", given_vertices, ring.size(), estimate,
                 rep.work);
  rep.simplified_vertices = given_vertices > ring.size() ? static_cast<int>(ring.size()) : 0;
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
