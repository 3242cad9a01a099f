// Grain types of an assembly under construction (internal to standalone/shapes): a shape
// decomposed once at unit equivalent diameter (BaseShape), scaled to each drawn size (scaled_type),
// and a registry that gives every (shape, snapped size) one type (TypeCache). Shapes come from the
// outline library (the series form, make_library_base) or from [[assembly.shape]] entries (own
// outlines and discs, assembly_mixture.cpp).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "shapes/assembly.hpp"
#include "shapes/assembly_input.hpp"

namespace clump2d {

// One shape decomposed at unit equivalent diameter, body frame (origin at the disc-union centroid).
struct BaseShape {
  std::string key;            // unique within the assembly: the TypeCache key (library shape or entry name)
  std::string type_prefix;    // type names start with it: "g07_high" (library), the entry name (mixture)
  std::string shape, series, outline_file;  // recorded per type; series "outline" for an own outline
  std::string units;          // own outlines: the [[assembly.shape]] units ("m", "mm", "um"); else ""
  bool disc = false;          // one circle of the drawn equivalent diameter
  DecompositionOptions decomposition;  // the knobs used (ignored for a disc)
  double deq = 0.0;           // m, the outline's own equivalent diameter (native size); 0 for a mixture disc
  double unit_area = 0.0;     // disc-union area at unit equivalent diameter (area of a grain = unit_area d_eq^2)
  std::vector<Circle> circles;  // relative to deq, centred on the disc-union centroid
  std::vector<Point> outline;   // relative to deq, same frame
  DecompositionReport report;
};

// The library shape's outline <shapes_dir>/<shape>_<series>.csv (the "high" file for series disc).
// budget_left (evaluations, decompose_cost.hpp): what the assembly's decompositions may still spend.
BaseShape make_library_base(const Context& ctx, const Options& o, const std::string& shape, const std::string& series,
                            double& budget_left);

// Fills b from an outline in metres: deq, the normalised outline, and b.circles (one circle of
// diameter 1 when b.disc, else decompose_outline with b.decomposition, within the smaller of its
// work budget and budget_left, which it then lowers by the work spent). A decomposition beyond its
// budget is the InputError of ctx's key `key` (the entry's fidelity), naming `file`.
void decompose_base(BaseShape& b, const std::vector<Point>& vertices_m, double& budget_left, const Context& ctx,
                    const std::string& key, const std::string& file);

// A disc without an outline (a [[assembly.shape]] disc = true): no native size.
void make_disc_base(BaseShape& b);

// The type of b at equivalent diameter deq (m).
GrainType scaled_type(const BaseShape& b, double deq);

// Type registry keyed by (BaseShape::key, snapped diameter): grains of one shape and size share a type.
class TypeCache {
 public:
  explicit TypeCache(double size_step) : size_step_(size_step) {}
  // Diameters snapped to the geometric grid 10 mm x (1 + size_step)^k (size_step 0: as drawn).
  double snapped(double deq) const;
  // The type of b at the drawn diameter deq_or_zero (snapped), or, when it is 0, at scale_or_zero
  // times b's own size; created on first use, appended to a.types.
  int get(Assembly& a, const BaseShape& b, double deq_or_zero, double scale_or_zero);

 private:
  double size_step_;
  std::map<std::pair<std::string, double>, int> index_;
};

}  // namespace clump2d
