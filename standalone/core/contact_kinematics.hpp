// Geometry and relative velocity of an element pair or an element-wall pair, shared by every law
// and by the contact dashpot so that they all see the same contact frame.
//
// Conventions (2-D, per unit thickness):
//   n      unit normal from element a's centre to element b's (image) centre;
//   t      = perp(n) = (-n_y, n_x), the tangent (counter-clockwise from n);
//   delta  overlap r_a + r_b - |sep|, m (positive when touching);
//   c      contact point, at distance r_a - delta/2 from a's centre along n (the middle of the
//          overlap lens), also what YADE's ScGeom and LIGGGHTS' hooke use as the lever point;
//   v_rel  velocity of b's material point at c minus a's, including the periodic cell's affine
//          field L x (grains store fluctuation velocities).
#pragma once

#include <cmath>

#include "core/math2.hpp"
#include "core/scene.hpp"

namespace clump2d {

struct PairFrame {
  Vec2 n, t;          // unit normal and tangent
  double distance;    // centre distance, m
  double overlap;     // m
  Vec2 arm_a, arm_b;  // contact point minus grain centroid (b: its image), m
  Vec2 branch;        // centroid of b's image minus centroid of a, m
  Vec2 v_rel;         // m/s
  int grain_a, grain_b;
};

// Separation vector between the element centres (b's image minus a), m. P is an ElementPair or
// its PairKey (the same a, b, image_x, image_y).
template <class P>
CLUMP2D_HOT_INLINE Vec2 pair_separation(const Scene& s, const P& p, Vec2& image) {
  image = s.image_offset(p.image_x, p.image_y);
  return Vec2{s.elements.wx[p.b] + image.x - s.elements.wx[p.a], s.elements.wy[p.b] + image.y - s.elements.wy[p.a]};
}

// Full frame of a pair whose separation is already known (distance > 0).
template <class P>
CLUMP2D_HOT_INLINE PairFrame pair_frame(const Scene& s, const P& p, Vec2 sep, Vec2 image, double distance) {
  const auto& el = s.elements;
  const auto& gr = s.grains;
  PairFrame f;
  f.distance = distance;
  f.n = (1.0 / distance) * sep;
  f.t = {-f.n.y, f.n.x};
  f.overlap = el.radius[p.a] + el.radius[p.b] - distance;
  f.grain_a = el.grain[p.a];
  f.grain_b = el.grain[p.b];
  const Vec2 ea{el.wx[p.a], el.wy[p.a]};
  const Vec2 c = ea + (el.radius[p.a] - 0.5 * f.overlap) * f.n;
  const Vec2 xa{gr.x[f.grain_a], gr.y[f.grain_a]};
  const Vec2 xb{gr.x[f.grain_b] + image.x, gr.y[f.grain_b] + image.y};
  f.arm_a = c - xa;
  f.arm_b = c - xb;
  f.branch = xb - xa;
  const Vec2 va = Vec2{gr.vx[f.grain_a], gr.vy[f.grain_a]} + spin_cross(gr.omega[f.grain_a], f.arm_a);
  const Vec2 vb = Vec2{gr.vx[f.grain_b], gr.vy[f.grain_b]} + spin_cross(gr.omega[f.grain_b], f.arm_b);
  f.v_rel = vb - va;
  if (s.cell.periodic) f.v_rel = f.v_rel + s.cell.velocity_gradient * f.branch;
  return f;
}

struct WallFrame {
  Vec2 n, t;        // n = wall normal (from the wall into the grains), t = perp(n)
  double overlap;   // m
  Vec2 arm;         // contact point minus grain centroid, m
  Vec2 v_rel;       // velocity of the element's material point at c minus the wall's, m/s
  int grain;
};

inline double wall_gap(const Scene& s, const WallPair& p) {
  const Wall& w = s.walls[p.wall];
  return dot(Vec2{s.elements.wx[p.element], s.elements.wy[p.element]} - w.point, w.normal);
}

inline WallFrame wall_frame(const Scene& s, const WallPair& p, double distance) {
  const auto& el = s.elements;
  const auto& gr = s.grains;
  const Wall& w = s.walls[p.wall];
  WallFrame f;
  f.n = w.normal;
  f.t = {-f.n.y, f.n.x};
  const double r = el.radius[p.element];
  f.overlap = r - distance;
  f.grain = el.grain[p.element];
  const Vec2 e{el.wx[p.element], el.wy[p.element]};
  const Vec2 c = e - (r - 0.5 * f.overlap) * f.n;
  const Vec2 x{gr.x[f.grain], gr.y[f.grain]};
  f.arm = c - x;
  Vec2 v = Vec2{gr.vx[f.grain], gr.vy[f.grain]} + spin_cross(gr.omega[f.grain], f.arm);
  if (s.cell.periodic) v = v + s.cell.velocity_gradient * x;
  f.v_rel = v - w.velocity;
  return f;
}

// Applies force f (N/m) on the element's grain and -f on the wall. Adds -f (x) arm to the contact
// virial: the Love stress of a wall box, -(1/A) sum over grains and their contacts of
// f (x) (x_c - x_g), counts the wall contacts too (for a grain pair the two terms make f (x) l).
inline void apply_wall_force(Scene& s, const WallFrame& fr, int wall, Vec2 f) {
  auto& gr = s.grains;
  gr.fx[fr.grain] += f.x;
  gr.fy[fr.grain] += f.y;
  gr.torque[fr.grain] += cross(fr.arm, f);
  s.walls[wall].force = s.walls[wall].force - f;
  Mat2& v = s.contact_virial;
  v.xx -= f.x * fr.arm.x;
  v.xy -= f.x * fr.arm.y;
  v.yx -= f.y * fr.arm.x;
  v.yy -= f.y * fr.arm.y;
}

}  // namespace clump2d
