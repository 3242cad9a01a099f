// Exact geometry of a union of overlapping discs (a clump's 2-D footprint).
//
// Why exact: a clump's mass, centroid and polar inertia must count overlaps once. Summing member
// discs double-counts the lens areas (YADE's default does this for spheres)
// (for the trimer of unit discs at (0,0),(1,0),(0.5,0.8): +49 % area as discs, +38 % mass as
// spheres), and grids or Monte Carlo leave a resolution-dependent error in the inertia that shifts the
// rotational critical timestep. Green's theorem over the circular arcs that bound the union gives
// area, first and second moments in closed form.
#pragma once

#include <vector>

namespace clump2d {

// One circular element in some frame (body or world). Units: metres.
struct Circle {
  double x = 0.0;
  double y = 0.0;
  double r = 0.0;
};

// One arc of the union boundary, traversed counter-clockwise around the union's interior
// (holes, if the union encloses one, are traversed clockwise). Angles in radians, measured
// from the +x axis at the arc's circle centre; end > start.
struct BoundaryArc {
  int circle = 0;  // index into the input circles
  double start = 0.0;
  double end = 0.0;
};

// Mass properties per unit thickness and per unit density: multiply by rho (kg/m^3) and by the
// thickness t (m) for kg and kg m^2.
struct UnionProperties {
  double area = 0.0;        // m^2
  double centroid_x = 0.0;  // m, in the input frame
  double centroid_y = 0.0;  // m
  double polar_moment = 0.0;  // m^4, J = integral of |p - centroid|^2 dA, about the centroid
  std::vector<BoundaryArc> boundary;  // arcs bounding the union
};

// Exact area, centroid and polar second moment of the union of the circles.
// Circles entirely inside another contribute nothing; identical circles count once.
// Throws std::invalid_argument for an empty list or a non-positive / non-finite radius.
UnionProperties disc_union_properties(const std::vector<Circle>& circles);

// Points along the union boundary (for pictures and Hausdorff distances): each arc sampled so
// that the chord deviation is at most max_chord_error (m). Returned as closed rings (one per
// boundary loop), first point not repeated.
std::vector<std::vector<std::pair<double, double>>> disc_union_outline(
    const std::vector<Circle>& circles, double max_chord_error);

}  // namespace clump2d
