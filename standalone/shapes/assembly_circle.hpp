// Circular specimens (the seed paper's section 4: "circular assemblies consisting of 1000 grains"):
// random sequential addition of an assembly's grains inside a disc instead of the rectangle of
// place_grains (assembly.cpp). The grains' types and sizes are drawn by build_assembly exactly as
// for a box; only the region differs. The domain is open: no periodic cell, no walls; the
// biaxial_protocol's boundary = "circular" drives the outer layer of grains.
#pragma once

#include <string>

#include "shapes/assembly.hpp"
#include "shapes/shape_library.hpp"

namespace clump2d {

// Radius (m) of the disc whose area is `grain_area / solid_fraction`.
double disc_radius_for(double grain_area, double solid_fraction);

// Places every grain of `a` (types set, positions ignored) entirely inside the disc of radius
// `radius` centred at (radius, radius), largest bounding radius first, without overlaps; sets
// a.cell_x = a.cell_y = 2 radius (the disc's bounding square, for pictures and the overlap rule) and
// a.boundary = "circle". Returns -1 on success, else the 0-based rank (in placement order) of the
// grain that found no place in `max_attempts` trials.
int place_grains_in_disc(Assembly& a, double radius, long max_attempts, Rng& rng);

// Grains (index) whose circles reach outside the disc inscribed in the cell (centre (cell_x/2,
// cell_y/2), radius cell_x/2), and the largest protrusion, m.
struct DiscCheck {
  int outside = 0;
  double max_protrusion = 0.0;
};
DiscCheck check_inside_disc(const Assembly& a);

}  // namespace clump2d
