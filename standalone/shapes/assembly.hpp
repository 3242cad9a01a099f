// Grain assemblies: N clumps drawn from the outline library following a grain size distribution,
// placed loose and without overlaps (random sequential addition on a cell grid), saved to CSV, and
// re-shaped at the same centroids and orientations for the medium and round series (the seed
// paper's section 4 procedure). The engine core calls build_assembly with the scene's [assembly]
// table; every key is declared once in assembly_keys() (see standalone/shapes/README.md).
#pragma once

#include <filesystem>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "geometry/disc_union.hpp"
#include "shapes/decompose.hpp"
#include "shapes/outline.hpp"

namespace clump2d {

struct GrainType {            // one decomposed shape, body frame: origin at the disc-union centroid
  std::string name;           // e.g. "g07_high_f0.02_d23.4mm", or "<entry name>_f0.02_d23.4mm" in a mixture
  std::string outline_file;   // where the outline came from ("" for discs)
  std::string series;         // "high" | "medium" | "round" | "disc"; in a mixture "outline" | "disc"
  double fidelity = 0.0;      // the knob used: target Hausdorff / d_eq
  std::vector<Circle> circles;  // metres, body frame
  // Added fields.
  std::string shape;          // library shape, e.g. "g07"; in a mixture the [[assembly.shape]] entry's name
  double scale = 1.0;         // linear size relative to the outline as read (a mixture disc: to 1 m)
  std::string units;          // a mixture outline's units ("m", "mm", "um"); "" otherwise
  std::string decomposition;  // "greedy" | "corners"; "" for a disc
  double descriptor_tolerance = 0.0;  // the corners method's knob used (0 for a disc)
  double min_radius = 0.0;    // the minimum-radius knob used, fraction of d_eq
  int max_circles = 0;        // the circle budget used (0 = none)
  double equivalent_diameter = 0.0;  // m, of the (scaled) outline
  double area = 0.0;          // m^2 per unit thickness, exact disc-union area
  double bounding_radius = 0.0;      // m, max over circles of |centre| + r (body frame)
  std::vector<Point> outline;        // m, the scaled outline in the body frame (for pictures)
  DecompositionReport report;        // decomposition quality (relative to d_eq)
};

struct PlacedGrain { int type = 0; double x = 0, y = 0, angle = 0; };  // world centroid (m), angle (rad)

// One [[assembly.shape]] entry of a mixture as drawn.
struct AssemblyShare {
  std::string name;
  double target = 0.0;           // the entry's fraction (by AssemblyReport::fraction_by)
  int grains = 0;
  double number_fraction = 0.0;  // grains / all grains
  double mass_fraction = 0.0;    // disc-union area / all grains' (one density for every grain)
};

struct AssemblyReport {
  double solid_fraction = 0.0;  // sum of disc-union areas / cell area
  double seconds = 0.0;         // wall time of build_assembly
  long attempts = 0;            // placement trials (random sequential addition)
  int swap_overlapping_pairs = 0;  // grain pairs overlapping right after a shape swap
  double swap_max_overlap = 0.0;   // m, largest circle-circle overlap right after the swap
  double expansion = 1.0;          // factor applied to the cell and centroids by overlap_rule = "expand"
  std::string overlap_rule;        // rule applied after a swap
  std::string fraction_by;         // a generated mixture: "number" | "mass"
  std::vector<AssemblyShare> shares;  // a generated mixture: per entry
};

struct Assembly {
  std::vector<GrainType> types;
  std::vector<PlacedGrain> grains;
  double cell_x = 0, cell_y = 0;  // size (m) of the periodic cell / wall box the grains were placed in, origin at (0,0)
  // Added fields.
  std::string boundary = "periodic";  // "periodic" | "walls"
  std::string series;                 // series of the types (all grains share it); "mixture" for [[assembly.shape]]
  // A mixture's '#' lines in the grains file (its entries and realized fractions): written, and
  // kept verbatim by read_assembly_csv, so that a reloaded mixture is saved again byte for byte.
  std::vector<std::string> notes;
  AssemblyReport report;
  std::filesystem::path save_to;      // [assembly] save: where a real run writes it ("" = nowhere)
};

// Reads the scene's [assembly] table; relative paths resolve against scene_dir, then against the data root
// (core/data_dir.hpp: <prefix>/share/clump2d, or the source tree of a build-tree binary); errors:
// InputError(scene_file, "assembly.<key>", reason).
Assembly build_assembly(const toml::table& assembly, const std::filesystem::path& scene_dir, const std::string& scene_file);

// Writes the grains to `file` and the grain types with their circles to the sibling
// "<stem>.types.csv"; each atomically (temporary file, then rename). A mixture (series "mixture")
// writes types file v2: the v1 columns plus decomposition, descriptor_tolerance, units, d_eq_m.
void write_assembly_csv(const Assembly&, const std::filesystem::path&);

// Reads what write_assembly_csv wrote (both files), exactly: types, circles, grains, cell.
// Errors: InputError(scene_file or file, "", reason).
Assembly read_assembly_csv(const std::filesystem::path& file, const std::string& scene_file);

std::filesystem::path types_file_for(const std::filesystem::path& grains_file);

// One row of the [assembly] key table: name, TOML type, unit, default, bounds, meaning.
struct AssemblyKey {
  const char* name;
  const char* type;
  const char* unit;
  const char* default_value;
  const char* bounds;
  const char* meaning;
};
const std::vector<AssemblyKey>& assembly_keys();
// The keys of one [[assembly.shape]] entry (a mixture's own outline or disc).
const std::vector<AssemblyKey>& assembly_shape_keys();
// A key table as `clump2d help scene` prints it: name (type, unit), default, bounds, then the meaning.
std::string format_assembly_keys(const std::vector<AssemblyKey>& keys);

// Pairs of grains whose circles overlap (periodic images included for a periodic cell), with the
// largest overlap depth (m). Wall penetrations count in `wall_hits` for a wall box.
struct OverlapCount {
  int pairs = 0;
  double max_depth = 0.0;
  int wall_hits = 0;
};
OverlapCount count_overlaps(const Assembly& a);

// World-frame circles of grain i.
std::vector<Circle> world_circles(const Assembly& a, std::size_t i);

// Sum of the grains' disc-union areas over the cell area (0 without a cell).
double assembly_solid_fraction(const Assembly& a);

}  // namespace clump2d
