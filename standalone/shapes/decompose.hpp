// Outline -> rigid clump of overlapping circles, with a fidelity knob. Two methods:
//
// "corners" (keeps the shape descriptors): every corner the roundness method finds on the outline
// gets a circle of the corner's own radius of curvature (the largest circle tangent to the outline
// at the corner's apex; at least min_radius), placed as deep into the corner as it fits; the rest
// is filled by the greedy cover below with those circles already chosen. The cover is tightened
// (smaller boundary coverage tolerance, so more and smaller dips along the sides) until the clump's
// Wadell roundness, angularity and convexity are each within descriptor_tolerance (relative) of the
// outline's and the Hausdorff bound holds, or the circle budget is spent (descriptors_met = false).
// Why: with the Hausdorff bound alone the cover rounds a sharp corner to the largest circle that
// keeps the bound (~0.1 d_eq at 0.02), which makes high-angular clumps as round as medium outlines.
//
// "greedy" (the original method): greedy set cover over candidate circles (a fine interior grid plus points on each convex
// corner's bisector). A candidate at p has radius dist(p, outline) + protrusion, so it pokes out of
// the outline by at most `protrusion` (any point of the disc is within that distance of the
// polygon); targets are boundary samples (covered when within the coverage tolerance of the disc)
// and interior samples (covered when inside). The candidate covering the most uncovered targets is
// taken (ties: larger radius), redundant circles are pruned, and the Hausdorff distance between
// the clump boundary and the outline is measured; if it exceeds the tolerance the coverage
// tolerance is tightened and the cover redone. Same idea as the "maximal inscribed circles"
// clump generators (e.g. Ferellec & McDowell 2010, CLUMP by Angelidakis et al. 2021), in 2-D.
#pragma once

#include <string>
#include <vector>

#include "geometry/disc_union.hpp"
#include "shapes/decompose_cost.hpp"
#include "shapes/outline.hpp"
#include "shapes/shape_metrics.hpp"

namespace clump2d {

struct DecompositionOptions {
  std::string method = "greedy";  // "greedy" | "corners"
  double tolerance = 0.02;   // target max boundary deviation (Hausdorff), fraction of d_eq
  double min_radius = 0.03;  // smallest allowed circle radius, fraction of d_eq
  int max_circles = 0;       // circle budget; 0 = as many as the tolerance needs
  double descriptor_tolerance = 0.10;  // corners: relative error allowed on roundness, angularity, convexity
  double work_budget = kDecompositionWorkBudget;  // evaluations (decompose_cost.hpp); beyond: DecompositionCostError
};

// The descriptors that define a series, of one boundary.
struct ShapeDescriptors {
  double roundness = 0.0;   // Wadell (shape_metrics.hpp)
  double angularity = 0.0;  // normalised bending energy
  double convexity = 0.0;   // area / hull area
};

struct DecompositionReport {
  int circles = 0;
  double area_ratio = 0.0;     // area(union of circles) / area(outline)
  double hausdorff = 0.0;      // Hausdorff(clump boundary, outline) / d_eq
  double min_radius = 0.0;     // smallest circle radius / d_eq
  double max_radius = 0.0;     // largest circle radius / d_eq
  double protrusion = 0.0;     // largest distance of the clump outside the outline / d_eq
  bool tolerance_met = false;  // hausdorff <= tolerance
  // Descriptors of the outline and of the clump's boundary (measured by both methods), and
  // whether each clump descriptor is within descriptor_tolerance of the outline's.
  ShapeDescriptors outline, clump;
  double descriptor_error = 0.0;  // largest relative error of the three
  bool descriptors_met = false;
  int corner_circles = 0;         // corners: circles placed at the outline's corners
  double work = 0.0;              // evaluations spent (decompose_cost.hpp)
  int simplified_vertices = 0;    // vertices decomposed, when the outline was simplified first (else 0)
};

struct Decomposition {
  std::vector<Circle> circles;  // same frame and units as the outline
  DecompositionReport report;
};

// Throws DecompositionCostError (decompose_cost.hpp) when the work would exceed options.work_budget:
// up front when decomposition_estimate does, else when the meter of its loops runs out.
Decomposition decompose_outline(const std::vector<Point>& ring, const DecompositionOptions& options);

// The work (evaluations) decompose_outline estimates up front for this outline and options.
double decomposition_estimate(const std::vector<Point>& ring, const DecompositionOptions& options);

// The outer boundary of a union of circles as one counter-clockwise ring (chord error 1e-3 deq):
// the ring shape descriptors are measured on.
std::vector<Point> clump_boundary_ring(const std::vector<Circle>& circles, double deq);

// Descriptors of a ring, and the largest relative error of `clump` against `outline`.
ShapeDescriptors descriptors_of(const ShapeMetrics& m);
double descriptor_error(const ShapeDescriptors& outline, const ShapeDescriptors& clump);

// Boundary points of the union of circles (arcs sampled every <= spacing, points inside another
// circle dropped). Unordered; for distances only.
std::vector<Point> sample_union_boundary(const std::vector<Circle>& circles, double spacing, WorkMeter* meter = nullptr);

// Symmetric Hausdorff distance between the outline (sampled every spacing) and the clump
// boundary, absolute units. protrusion (optional): the largest distance of a clump boundary
// point outside the outline.
double clump_hausdorff(const std::vector<Point>& ring, const std::vector<Circle>& circles, double spacing,
                       double* protrusion = nullptr, WorkMeter* meter = nullptr);

}  // namespace clump2d
