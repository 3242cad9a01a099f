// Outline -> rigid clump of overlapping circles, with a fidelity knob.
//
// Method: greedy set cover over candidate circles (a fine interior grid plus points on each convex
// corner's bisector). A candidate at p has radius dist(p, outline) + protrusion, so it pokes out of
// the outline by at most `protrusion` (any point of the disc is within that distance of the
// polygon); targets are boundary samples (covered when within the coverage tolerance of the disc)
// and interior samples (covered when inside). The candidate covering the most uncovered targets is
// taken (ties: larger radius), redundant circles are pruned, and the Hausdorff distance between
// the clump boundary and the outline is measured; if it exceeds the tolerance the coverage
// tolerance is tightened and the cover redone. Same idea as the "maximal inscribed circles"
// clump generators (e.g. Ferellec & McDowell 2010, CLUMP by Angelidakis et al. 2021), in 2-D.
#pragma once

#include <vector>

#include "geometry/disc_union.hpp"
#include "shapes/outline.hpp"

namespace clump2d {

struct DecompositionOptions {
  double tolerance = 0.02;   // target max boundary deviation (Hausdorff), fraction of d_eq
  double min_radius = 0.03;  // smallest allowed circle radius, fraction of d_eq
  int max_circles = 0;       // circle budget; 0 = as many as the tolerance needs
};

struct DecompositionReport {
  int circles = 0;
  double area_ratio = 0.0;     // area(union of circles) / area(outline)
  double hausdorff = 0.0;      // Hausdorff(clump boundary, outline) / d_eq
  double min_radius = 0.0;     // smallest circle radius / d_eq
  double max_radius = 0.0;     // largest circle radius / d_eq
  double protrusion = 0.0;     // largest distance of the clump outside the outline / d_eq
  bool tolerance_met = false;  // hausdorff <= tolerance
};

struct Decomposition {
  std::vector<Circle> circles;  // same frame and units as the outline
  DecompositionReport report;
};

Decomposition decompose_outline(const std::vector<Point>& ring, const DecompositionOptions& options);

// Boundary points of the union of circles (arcs sampled every <= spacing, points inside another
// circle dropped). Unordered; for distances only.
std::vector<Point> sample_union_boundary(const std::vector<Circle>& circles, double spacing);

// Symmetric Hausdorff distance between the outline (sampled every spacing) and the clump
// boundary, absolute units. protrusion (optional): the largest distance of a clump boundary
// point outside the outline.
double clump_hausdorff(const std::vector<Point>& ring, const std::vector<Circle>& circles, double spacing,
                       double* protrusion = nullptr);

}  // namespace clump2d
