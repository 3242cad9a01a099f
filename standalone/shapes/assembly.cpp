// build_assembly: the [assembly] table's three forms (generate, file, from) and the mixture
// generation of [[assembly.shape]] entries (assembly.hpp; the keys in assembly_keys.cpp).
#include "shapes/assembly.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "core/data_dir.hpp"
#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "shapes/assembly_circle.hpp"
#include "shapes/assembly_csv.hpp"
#include "shapes/assembly_input.hpp"
#include "shapes/assembly_mixture.hpp"
#include "shapes/assembly_overlap.hpp"
#include "shapes/assembly_types.hpp"
#include "shapes/gsd_sampler.hpp"
#include "shapes/shape_library.hpp"

namespace clump2d {

namespace {

const char* kGenerationKeys[] = {"series", "shapes", "fidelity", "min_radius", "max_circles", "decomposition",
                                 "descriptor_tolerance", "count", "gsd",
                                 "sizing", "size_step", "solid_fraction", "aspect", "boundary", "region", "seed",
                                 "max_attempts", "from", "overlap_rule", "shapes_dir", "shape", "fraction_by"};

// The library shapes of the series form, decomposed on first use (a missing outline is reported
// when a grain first needs it, as before the mixture form existed).
class LibraryBases {
 public:
  LibraryBases(const Context& ctx, const Options& o) : ctx_(ctx), o_(o) {}
  const BaseShape& get(const std::string& shape) {
    auto it = bases_.find(shape);
    if (it == bases_.end()) it = bases_.emplace(shape, make_library_base(ctx_, o_, shape, o_.series, budget_left_)).first;
    return it->second;
  }

 private:
  const Context& ctx_;
  const Options& o_;
  std::map<std::string, BaseShape> bases_;
  double budget_left_ = kAssemblyDecompositionWorkBudget;  // evaluations (decompose_cost.hpp)
};

std::vector<Placed> placed_of(const Assembly& a) {
  std::vector<Placed> p;
  for (const PlacedGrain& g : a.grains) p.push_back({g.x, g.y, g.angle});
  return p;
}

std::vector<int> types_of(const Assembly& a) {
  std::vector<int> t;
  for (const PlacedGrain& g : a.grains) t.push_back(g.type);
  return t;
}

void apply_overlap_rule(const Context& ctx, const Options& o, Assembly& a) {
  const bool periodic = a.boundary == "periodic";
  std::vector<Placed> p = placed_of(a);
  std::vector<int> tt = types_of(a);
  OverlapCount oc = count_overlaps_impl(a.types, p, tt, a.cell_x, a.cell_y, periodic);
  a.report.overlap_rule = o.overlap_rule;
  a.report.swap_overlapping_pairs = oc.pairs + oc.wall_hits;
  a.report.swap_max_overlap = oc.max_depth;
  if (oc.pairs + oc.wall_hits == 0 || o.overlap_rule == "keep") return;
  if (o.overlap_rule == "error")
    throw ctx.error("overlap_rule", "swapping shapes made " + std::to_string(oc.pairs) + " overlapping pairs and " +
                                        std::to_string(oc.wall_hits) + " wall penetrations (largest overlap " +
                                        fmt(oc.max_depth * 1e3) + " mm)");
  // Expand: scale the cell and every centroid by s (orientation and size unchanged) until no
  // overlap is left; s grows in 0.1 % steps, so it is the smallest such factor to 0.1 %.
  double s = 1.0;
  std::vector<Placed> q = p;
  while (true) {
    s *= 1.001;
    if (s > 2.0) throw ctx.error("overlap_rule", "expanding the assembly by 2x did not remove the overlaps");
    for (std::size_t i = 0; i < p.size(); ++i) {
      q[i].x = p[i].x * s;
      q[i].y = p[i].y * s;
    }
    if (!periodic) {
      // In a wall box, expand about the box centre so that grains move away from every wall.
      for (std::size_t i = 0; i < p.size(); ++i) {
        q[i].x = 0.5 * a.cell_x * s + (p[i].x - 0.5 * a.cell_x) * s;
        q[i].y = 0.5 * a.cell_y * s + (p[i].y - 0.5 * a.cell_y) * s;
      }
    }
    OverlapCount c = count_overlaps_impl(a.types, q, tt, a.cell_x * s, a.cell_y * s, periodic);
    if (c.pairs + c.wall_hits == 0) break;
  }
  a.cell_x *= s;
  a.cell_y *= s;
  for (std::size_t i = 0; i < p.size(); ++i) {
    a.grains[i].x = q[i].x;
    a.grains[i].y = q[i].y;
  }
  a.report.expansion = s;
}

}  // namespace

double assembly_solid_fraction(const Assembly& a) {
  double area = 0;
  for (const PlacedGrain& g : a.grains) area += a.types[g.type].area;
  return a.cell_x * a.cell_y > 0 ? area / (a.cell_x * a.cell_y) : 0.0;
}

std::vector<Circle> world_circles(const Assembly& a, std::size_t i) {
  std::vector<Circle> out;
  const PlacedGrain& g = a.grains[i];
  world(a.types[g.type], {g.x, g.y, g.angle}, out);
  return out;
}

OverlapCount count_overlaps(const Assembly& a) {
  return count_overlaps_impl(a.types, placed_of(a), types_of(a), a.cell_x, a.cell_y, a.boundary == "periodic");
}

Assembly build_assembly(const toml::table& table, const std::filesystem::path& scene_dir, const std::string& scene_file) {
  const auto t0 = std::chrono::steady_clock::now();
  Context ctx{scene_file, scene_dir, ""};
  check_known_keys(ctx, table, assembly_keys());
  Assembly a;
  const bool mixture = table.get("shape") != nullptr;
  if (table.get("file")) {
    for (const char* k : kGenerationKeys)
      if (table.get(k)) throw ctx.error(k, "not allowed together with 'file' (a saved assembly is loaded as is)");
    std::filesystem::path f = resolve(ctx, "file", get_string(ctx, table, "file"), true);
    check_input_file(f, "assembly file", kMaxAssemblyBytes, scene_file, "assembly.file");
    a = read_assembly_csv(f, scene_file);
  } else {
    if (!mixture && table.get("fraction_by"))
      throw ctx.error("fraction_by", "only with [[assembly.shape]] entries (the basis of their fractions)");
    if (mixture && table.get("from"))
      throw ctx.error("from", "not allowed together with [[assembly.shape]]: a swap gives every saved grain the "
                              "library outline of `series` at its shape number; a mixture entry has no series to swap to");
    if (!table.get("from") && table.get("overlap_rule"))
      throw ctx.error("overlap_rule", "only with 'from' (it resolves the overlaps a swap of outlines creates; a "
                                      "generated assembly has none)");
    Options o = read_options(ctx, table, mixture);
    a.boundary = o.boundary;
    a.series = o.series;
    TypeCache cache(o.size_step);
    LibraryBases library(ctx, o);
    if (table.get("from")) {
      for (const char* k : {"count", "gsd", "sizing", "size_step", "solid_fraction", "aspect", "boundary", "region", "seed",
                            "max_attempts"})
        if (table.get(k)) throw ctx.error(k, "not allowed together with 'from' (sizes and positions come from the saved assembly)");
      if (table.get("shapes"))
        throw ctx.error("shapes", "not allowed together with 'from' (every saved grain keeps its own shape number; "
                                  "only its outline's series changes)");
      std::filesystem::path f = resolve(ctx, "from", get_string(ctx, table, "from"), true);
      check_input_file(f, "assembly file", kMaxAssemblyBytes, scene_file, "assembly.from");
      SavedGrains s = read_grains_file(f);
      if (s.series == "mixture")
        throw ctx.error("from", "'" + f.string() + "' is a mixture ([[assembly.shape]]): its grains have no library "
                                "shape to swap; load it as is with file =");
      a.cell_x = s.cell_x;
      a.cell_y = s.cell_y;
      a.boundary = s.boundary;
      for (const SavedGrain& g : s.grains) {
        int type = cache.get(a, library.get(g.shape), 0.0, g.scale);
        a.grains.push_back({type, g.x, g.y, g.angle});
      }
      apply_overlap_rule(ctx, o, a);
    } else {
      Rng rng(o.seed);
      const int n = o.count;
      if (mixture) {
        draw_mixture(a, read_mixture(ctx, table, o), o, rng);
      } else {
        // Balanced shape draw: each shape equally often, shuffled (Fisher-Yates).
        std::vector<int> shape_of(n);
        for (int i = 0; i < n; ++i) shape_of[i] = i % static_cast<int>(o.shapes.size());
        for (int i = n - 1; i > 0; --i) std::swap(shape_of[i], shape_of[static_cast<int>(rng.uniform() * (i + 1))]);
        GsdSampler gsd(o.gsd);
        // Stratified sizes: one draw in each 1/n quantile band, then shuffled against the shapes.
        std::vector<double> d(n);
        for (int i = 0; i < n; ++i) d[i] = gsd((i + rng.uniform()) / n);
        for (int i = n - 1; i > 0; --i) std::swap(d[i], d[static_cast<int>(rng.uniform() * (i + 1))]);
        for (int i = 0; i < n; ++i) {
          const BaseShape& b = library.get(o.shapes[shape_of[i]]);
          int type = o.sizing == "native" ? cache.get(a, b, 0.0, 1.0) : cache.get(a, b, d[i], 0.0);
          a.grains.push_back({type, 0, 0, 0});
        }
      }
      double area = 0;
      for (const PlacedGrain& g : a.grains) area += a.types[g.type].area;
      if (o.region == "circle") {
        // Same types, sizes and random stream as a box up to here; only the placement differs.
        const int failed = place_grains_in_disc(a, disc_radius_for(area, o.solid_fraction), o.max_attempts, rng);
        if (failed >= 0)
          throw ctx.error("solid_fraction", "could not place grain " + std::to_string(failed + 1) + " of " +
                                                std::to_string(n) + " inside the disc without overlap after " +
                                                std::to_string(o.max_attempts) + " attempts at solid fraction " +
                                                fmt(o.solid_fraction) + "; lower solid_fraction or raise max_attempts");
      } else {
        double cell_area = area / o.solid_fraction;
        a.cell_x = std::sqrt(cell_area / o.aspect);
        a.cell_y = o.aspect * a.cell_x;
        const int failed = place_grains_in_box(a, o.max_attempts, rng);
        if (failed >= 0)
          throw ctx.error("solid_fraction", "could not place grain " + std::to_string(failed + 1) + " of " + std::to_string(n) +
                                                " without overlap after " + std::to_string(o.max_attempts) +
                                                " attempts at solid fraction " + fmt(o.solid_fraction) +
                                                "; lower solid_fraction or raise max_attempts");
      }
    }
  }
  a.report.solid_fraction = assembly_solid_fraction(a);
  if (table.get("save")) {
    // Only checked here: the files are written by a real run once the whole scene is valid
    // (runner.cpp), never at read time (a --dry-run, or a scene with a later error, writes nothing).
    std::vector<std::filesystem::path> inputs;
    for (const char* k : {"file", "from"})
      if (table.get(k)) inputs.push_back(resolve(ctx, k, get_string(ctx, table, k), true));
    a.save_to = checked_save_target(get_string(ctx, table, "save"), scene_dir, scene_file, inputs);
  }
  a.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return a;
}

}  // namespace clump2d
