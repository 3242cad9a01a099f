// Measurements the biaxial protocol and its servo need each step, computed straight from the
// Scene's arrays: Love stress from the contact virial, wall stresses, stiffness estimates for the
// servo gain, the unbalanced-force ratio. Compression positive; 2-D quantities per unit thickness.
#pragma once

#include "core/math2.hpp"
#include "core/scene.hpp"

namespace clump2d {

// Indices of the four walls of a biaxial box in Scene::walls, -1 when absent.
struct WallBox {
  int left = -1, right = -1, bottom = -1, top = -1;
  bool complete() const { return left >= 0 && right >= 0 && bottom >= 0 && top >= 0; }
};
WallBox find_wall_box(const Scene& scene);

// Domain size (width along x, height along y, m) of the periodic cell (column lengths) or the box.
Vec2 biaxial_domain(const Scene& scene, const WallBox& box);

// Love-Weber stress (1/A) sum f (x) l over contacts (grain-centroid branch vectors), symmetrised,
// Pa; with `kinetic`, plus (1/A) sum m v (x) v of the fluctuation velocities (the dynamic part,
// positive like a gas pressure). A is the cell area or the box area.
struct Stress2 {
  double xx = 0, yy = 0, xy = 0;
  double mean() const { return 0.5 * (xx + yy); }
};
Stress2 love_stress(const Scene& scene, double area, bool kinetic);

// Wall stresses of a box: mean normal force of the left and right walls per unit height (xx) and
// of the bottom and top walls per unit width (yy), Pa.
Stress2 wall_stress(const Scene& scene, const WallBox& box);

// dsigma_xx/deps_xx and dsigma_yy/deps_yy (Pa) at fixed grain positions.
// Periodic cell: affine stiffness (1/A) sum (kn n_i^2 + ks t_i^2) l_i^2 over touching pairs, the
// exact first response of the Love stress to an affine strain increment of axis i.
// Wall box: the wall contacts in parallel, (N_left + N_right) kn W / (4 H) for xx (both walls move
// by eps W / 2), likewise for yy; an upper bound of the box's response (the packing is in series).
Vec2 servo_stiffness(const Scene& scene, const WallBox& box, bool periodic);

}  // namespace clump2d
