#include "shapes/assembly_overlap.hpp"

#include <limits>

namespace clump2d {

void world(const GrainType& t, const Placed& p, std::vector<Circle>& out) {
  out.clear();
  const double c = std::cos(p.angle), s = std::sin(p.angle);
  for (const Circle& ci : t.circles) out.push_back({p.x + c * ci.x - s * ci.y, p.y + s * ci.x + c * ci.y, ci.r});
}

double pair_depth(const std::vector<Circle>& a, const std::vector<Circle>& b, double dx, double dy) {
  double depth = -std::numeric_limits<double>::infinity();
  for (const Circle& p : a)
    for (const Circle& q : b) {
      double ex = q.x + dx - p.x, ey = q.y + dy - p.y, rr = p.r + q.r;
      double d2 = ex * ex + ey * ey;
      if (d2 < rr * rr) depth = std::max(depth, rr - std::sqrt(d2));
    }
  return depth;
}

double wall_depth(const std::vector<Circle>& a, double lx, double ly) {
  double d = -std::numeric_limits<double>::infinity();
  for (const Circle& c : a)
    d = std::max({d, c.r - c.x, c.x + c.r - lx, c.r - c.y, c.y + c.r - ly});
  return d;
}

OverlapCount count_overlaps_impl(const std::vector<GrainType>& types, const std::vector<Placed>& grains,
                                 const std::vector<int>& type_of, double lx, double ly, bool periodic) {
  OverlapCount oc;
  double rmax = 0;
  for (int t : type_of) rmax = std::max(rmax, types[t].bounding_radius);
  Grid grid(lx, ly, 2 * rmax, grains.size());
  for (std::size_t i = 0; i < grains.size(); ++i) grid.insert(static_cast<int>(i), grains[i].x, grains[i].y);
  std::vector<Circle> wa, wb;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const GrainType& ti = types[type_of[i]];
    world(ti, grains[i], wa);
    if (!periodic && wall_depth(wa, lx, ly) > 0) ++oc.wall_hits;
    grid.neighbours(grains[i].x, grains[i].y, periodic, [&](int j) {
      if (j <= static_cast<int>(i)) return;
      const GrainType& tj = types[type_of[j]];
      double dx = grains[j].x - grains[i].x, dy = grains[j].y - grains[i].y;
      double sx = 0, sy = 0;
      if (periodic) {
        sx = min_image(dx, lx) - dx;
        sy = min_image(dy, ly) - dy;
      }
      double ddx = dx + sx, ddy = dy + sy;
      double reach = ti.bounding_radius + tj.bounding_radius;
      if (ddx * ddx + ddy * ddy >= reach * reach) return;
      world(tj, grains[j], wb);
      double d = pair_depth(wa, wb, sx, sy);
      if (d > 0) {
        ++oc.pairs;
        oc.max_depth = std::max(oc.max_depth, d);
      }
    });
  }
  return oc;
}

}  // namespace clump2d
