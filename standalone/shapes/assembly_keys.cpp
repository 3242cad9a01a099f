// The [assembly] and [[assembly.shape]] keys, declared once: the reader checks against them,
// `clump2d help scene` and `clump2d shapes keys` print them, standalone/shapes/README.md tabulates them.
#include "shapes/assembly.hpp"

#include <string>

namespace clump2d {

const std::vector<AssemblyKey>& assembly_keys() {
  static const std::vector<AssemblyKey> keys = {
      {"shapes_dir", "string", "path", "\"cases/shapes\"", "directory holding <shape>_<series>.csv",
       "outline library; relative to the scene directory, then to the repository root"},
      {"series", "string", "-", "\"high\"", "high, medium, round, disc",
       "angularity series of every grain; disc = one circle of the same equivalent diameter (library form)"},
      {"shapes", "array of strings", "-", "all 16: g01 ... g16", "names present in shapes_dir",
       "shape types drawn from, in equal numbers (shuffled; library form; own shapes and fractions: "
       "[[assembly.shape]])"},
      {"fidelity", "float", "fraction of d_eq", "0.02", "[0.002, 0.2]",
       "target Hausdorff distance between clump boundary and outline"},
      {"min_radius", "float", "fraction of d_eq", "0.03", "[0.002, 0.5]", "smallest circle radius allowed"},
      {"max_circles", "integer", "-", "0", "[0, 1000]", "circle budget per grain; 0 = as many as fidelity needs"},
      {"decomposition", "string", "-", "\"greedy\"", "greedy, corners",
       "greedy: Hausdorff-bounded area cover (rounds sharp corners to the bound); corners: a circle of each "
       "corner's own radius of curvature (>= min_radius), the rest filled until the clump keeps the outline's "
       "roundness, angularity and convexity within descriptor_tolerance"},
      {"descriptor_tolerance", "float", "relative", "0.10", "[0.01, 1]",
       "corners: relative error allowed on the clump's roundness, angularity and convexity"},
      {"count", "integer", "-", "1000", "[1, 2000000]", "number of grains generated"},
      {"gsd", "array of [d_mm, percent]", "mm, % passing by mass", "[[10,0],[20,40],[30,75],[40,100]]",
       "d in [0.001, 10000] mm strictly increasing; percent non-decreasing from 0 to 100, all finite",
       "grain size distribution by equivalent diameter; log-linear between rows"},
      {"sizing", "string", "-", "\"gsd\"", "gsd, native",
       "gsd: sizes drawn from gsd; native: every grain at its library size (5-20 mm equivalent radius), or a "
       "[[assembly.shape]] outline at its own size in its units (no discs)"},
      {"size_step", "float", "relative", "0.05", "[0, 0.5]",
       "diameters snapped to a geometric grid of this ratio - 1 so grains share types; 0 = no snapping"},
      {"solid_fraction", "float", "-", "0.40", "(0, 0.65]", "sum of grain areas / cell area of the loose assembly"},
      {"aspect", "float", "-", "1.0", "[0.1, 10]", "cell_y / cell_x"},
      {"boundary", "string", "-", "\"periodic\"", "periodic, walls",
       "periodic cell, or wall box (grains entirely inside); not with region = \"circle\""},
      {"region", "string", "-", "\"box\"", "box, circle",
       "box: the cell_x x cell_y rectangle; circle: a disc of area (grain area / solid_fraction), grains entirely "
       "inside, open domain (no cell, no walls; for biaxial_protocol boundary = \"circular\"); no aspect, no boundary"},
      {"seed", "integer", "-", "1", ">= 0", "random seed (sizes, shape draw, positions, orientations)"},
      {"max_attempts", "integer", "-", "20000", "[1, 10000000]",
       "random placement trials per grain before giving up"},
      {"file", "string", "path", "none", "a grains CSV with its .types.csv",
       "load a saved assembly (library form or mixture) as is (no other key allowed except save)"},
      {"from", "string", "path", "none", "a grains CSV",
       "take centroids, orientations and sizes from a saved library-form assembly and give every grain the shape of "
       "`series` (not of a saved mixture, not with [[assembly.shape]])"},
      {"overlap_rule", "string", "-", "\"expand\"", "expand, keep, error",
       "after a swap (from): expand = scale cell and centroids by the smallest factor (0.1 % steps) that removes "
       "every overlap; keep = leave overlaps for the engine; error = fail if any"},
      {"save", "string", "path", "none", "writable path", "write the built assembly (grains CSV + .types.csv)"},
      {"shape", "array of tables", "-", "none", "1 to 1000 [[assembly.shape]] entries",
       "a mixture of own outlines and discs, each with a fraction (keys below); replaces series, shapes and "
       "shapes_dir; not with file or from"},
      {"fraction_by", "string", "-", "\"number\"", "number, mass",
       "basis of every [[assembly.shape]] fraction: share of the grain count, or of the mass (disc-union area x "
       "the scene's density, one for every grain)"},
  };
  return keys;
}

const std::vector<AssemblyKey>& assembly_shape_keys() {
  static const std::vector<AssemblyKey> keys = {
      {"outline", "string", "path", "none (this or disc)", "an outline file: .csv/.txt vertex list or .svg path",
       "the grain's outline, drawn at the assembly's sizes; relative to the scene directory, then to the data "
       "directory"},
      {"units", "string", "-", "none (required with outline)", "m, mm, um",
       "unit of the outline's coordinates (SVG: of its user units); a vertex-list header naming a unit (x_m, x_mm, "
       "x_um) must agree, else an error"},
      {"disc", "boolean", "-", "false", "true",
       "a disc (one circle) of the drawn equivalent diameter, instead of an outline"},
      {"name", "string", "-", "the outline file's stem, or \"disc\"", "letters, digits, _ - . +; unique",
       "the entry's name in the assembly CSV (shape column) and in its type names"},
      {"fraction", "float", "-", "1 if the only entry, else required", "(0, 1]; all entries sum to 1 within 1e-9",
       "share of the grains by number or by mass ([assembly] fraction_by)"},
      {"fidelity", "float", "fraction of d_eq", "the [assembly] value", "[0.002, 0.2]",
       "as in [assembly], for this entry's outline"},
      {"min_radius", "float", "fraction of d_eq", "the [assembly] value", "[0.002, 0.5]",
       "as in [assembly], for this entry's outline"},
      {"max_circles", "integer", "-", "the [assembly] value", "[0, 1000]", "as in [assembly], for this entry's outline"},
      {"decomposition", "string", "-", "the [assembly] value", "greedy, corners",
       "as in [assembly], for this entry's outline"},
      {"descriptor_tolerance", "float", "relative", "the [assembly] value", "[0.01, 1]",
       "as in [assembly], for this entry's outline"},
  };
  return keys;
}

std::string format_assembly_keys(const std::vector<AssemblyKey>& keys) {
  std::string o;
  for (const AssemblyKey& k : keys)
    o += std::string("  ") + k.name + " (" + k.type + ", " + k.unit + ")  default " + k.default_value + "  bounds " +
         k.bounds + "\n      " + k.meaning + "\n";
  return o;
}

}  // namespace clump2d
