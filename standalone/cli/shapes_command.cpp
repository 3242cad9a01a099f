#include "cli/shapes_command.hpp"

#include "cli/cli_errors.hpp"
#include "cli/from_image_command.hpp"

#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <toml++/toml.h>

#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "core/output_target.hpp"
#include "shapes/assembly.hpp"
#include "shapes/decompose.hpp"
#include "shapes/shape_library.hpp"
#include "shapes/shape_metrics.hpp"
#include "shapes/svg_picture.hpp"
#include "svg_png.hpp"

namespace clump2d {
namespace {

struct ShapesArgs {
  std::uint64_t seed = kLibrarySeed;
  std::string preset = "default";
  std::string out_dir = "cases/shapes";
  std::vector<std::string> outlines;
  std::vector<std::string> outline_files;  // positional: `shapes measure FILE...` (same as --outline)
  std::string library;
  std::string series = "all";
  DecompositionOptions decomposition;
  std::string table;
  std::string svg;
  std::string png;  // the assembly picture as PNG (svg_png.hpp)
  int columns = 3;
  std::string scene;
  std::string assembly_out;
  std::string assembly_in;
};

std::vector<std::filesystem::path> outline_list(const ShapesArgs& a) {
  std::vector<std::filesystem::path> files;
  for (const std::string& f : a.outline_files) files.emplace_back(f);
  for (const std::string& f : a.outlines) files.emplace_back(f);
  if (!a.library.empty()) {
    std::vector<std::string> series = a.series == "all" ? kSeries : std::vector<std::string>{a.series};
    for (int i = 0; i < kLibraryTypes; ++i)
      for (const std::string& s : series) files.push_back(std::filesystem::path(a.library) / library_file(i, s));
  }
  if (files.empty()) throw InputError("", "--outline", "give outline files (FILE... or --outline FILE...) or --library DIR");
  return files;
}

// Every file a shapes subcommand will write, refused up front (exit 2, naming the option) when it
// exists and is not a regular file: the write would replace a device, pipe or link.
void check_shapes_outputs(const ShapesArgs& a, const std::string& out_option = "") {
  if (!a.table.empty()) check_output_target(a.table, "", "--table");
  if (!a.svg.empty()) check_output_target(a.svg, "", "--svg");
  if (!a.png.empty()) check_output_target(a.png, "", "--png");
  if (!a.assembly_out.empty())
    for (const std::filesystem::path& f : {std::filesystem::path(a.assembly_out), types_file_for(a.assembly_out)})
      check_output_target(f, "", "--out");
  if (out_option.empty()) return;
  const std::filesystem::path dir = a.out_dir;
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::symlink_status(dir, ec)) && !std::filesystem::is_directory(std::filesystem::symlink_status(dir, ec)))
    check_output_target(dir, "", out_option);
  for (int i = 0; i < kLibraryTypes; ++i)
    for (const std::string& s : kSeries) check_output_target(dir / library_file(i, s), "", out_option);
  for (const char* f : {"metrics.csv", "README.md"}) check_output_target(dir / f, "", out_option);
}

// The assembly picture as SVG and/or PNG (one drawing, shapes/svg_picture.hpp).
void write_assembly_pictures(const Assembly& as, const ShapesArgs& a) {
  if (a.svg.empty() && a.png.empty()) return;
  const std::string text = assembly_svg_text(as);
  if (!a.svg.empty()) write_file_atomic(a.svg, text);
  if (!a.png.empty()) write_png_from_svg(text, a.png, 200.0, "--png");
}

void metrics_columns(std::ostream& o, const ShapeMetrics& m) {
  o << m.area * 1e6 << "," << m.equivalent_diameter * 1e3 << "," << m.elongation << "," << m.convexity << ","
    << m.roundness << "," << m.corners << "," << m.angularity;
}
const char* kMetricsHeader = "area_mm2,d_eq_mm,elongation,convexity,roundness,corners,angularity";

std::string prefixed(const std::string& prefix) {
  std::string out, cur;
  std::istringstream in(kMetricsHeader);
  while (std::getline(in, cur, ',')) out += (out.empty() ? "" : ",") + prefix + cur;
  return out;
}

void run_decompose(const ShapesArgs& a, bool decompose) {
  check_shapes_outputs(a);
  std::ostringstream table;
  table.precision(6);
  table << "outline," << prefixed("outline_");
  if (decompose)
    table << ",method,fidelity,min_radius_knob,max_circles,circles,corner_circles,area_ratio,hausdorff_rel,min_radius_rel,"
             "max_radius_rel,protrusion_rel,tolerance_met,descriptor_error,descriptors_met,"
          << prefixed("clump_");
  table << "\n";
  std::vector<ShapePanel> panels;
  std::vector<std::string> unmet;
  for (const std::filesystem::path& f : outline_list(a)) {
    Outline o = read_outline(f);
    ShapeMetrics mo = measure_shape(o.vertices);
    table << f.string() << ",";
    metrics_columns(table, mo);
    ShapePanel panel{o.vertices, {}, f.stem().string()};
    if (decompose) {
      Decomposition d;
      try {
        d = decompose_outline(o.vertices, a.decomposition);
      } catch (const DecompositionCostError& e) {
        throw InputError(f.string(), "--fidelity", e.what());
      } catch (const InputError&) {
        throw;
      } catch (const std::runtime_error& err) {
        // A needle or sliver thinner than the smallest circle: the outline's fault, named (exit 2).
        throw InputError(f.string(), "--min-radius", std::string("cannot be decomposed: ") + err.what() +
                                                         " (the outline is thinner than its smallest circle: lower --min-radius, or widen the outline)");
      }
      const DecompositionReport& r = d.report;
      ShapeMetrics mc = measure_shape(clump_boundary_ring(d.circles, mo.equivalent_diameter));
      table << "," << a.decomposition.method << "," << a.decomposition.tolerance << "," << a.decomposition.min_radius
            << "," << a.decomposition.max_circles << "," << r.circles << "," << r.corner_circles << "," << r.area_ratio
            << "," << r.hausdorff << "," << r.min_radius << "," << r.max_radius << "," << r.protrusion << ","
            << (r.tolerance_met ? 1 : 0) << "," << r.descriptor_error << "," << (r.descriptors_met ? 1 : 0) << ",";
      if (!r.descriptors_met)
        unmet.push_back(f.string() + ": descriptor error " + std::to_string(r.descriptor_error) + " > " +
                        std::to_string(a.decomposition.descriptor_tolerance) +
                        (a.decomposition.max_circles > 0 ? " within the budget of " + std::to_string(a.decomposition.max_circles) + " circles" : ""));
      metrics_columns(table, mc);
      panel.circles = d.circles;
      std::ostringstream cap;
      cap.precision(3);
      cap << f.stem().string() << ": " << r.circles << " circles, H " << r.hausdorff;
      panel.caption = cap.str();
    }
    table << "\n";
    panels.push_back(panel);
  }
  if (a.table.empty()) std::cout << table.str();
  else write_file_atomic(a.table, table.str());
  if (!a.svg.empty()) write_shapes_svg(panels, a.columns, a.svg);
  // Roundness, angularity and convexity of the clump against the outline's: say so loudly when a
  // decomposition does not keep them (the table's descriptors_met column says which).
  for (const std::string& u : unmet) std::cerr << "shapes decompose: descriptors not kept: " << u << "\n";
}

toml::table assembly_table(const std::string& scene) {
  toml::table root;
  const std::string text = read_input_file(scene, "scene file", kMaxSceneBytes);
  check_toml_key_depth(text, scene);
  try {
    root = toml::parse(text, scene);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << e.description() << " at line " << e.source().begin.line;
    throw InputError(scene, "", msg.str());
  }
  const toml::table* t = root["assembly"].as_table();
  if (!t) throw InputError(scene, "assembly", "the scene has no [assembly] table");
  return *t;
}

void print_assembly(const Assembly& as) {
  int circles = 0;
  for (const PlacedGrain& g : as.grains) circles += static_cast<int>(as.types[g.type].circles.size());
  std::cout << "assembly: " << as.grains.size() << " grains, " << as.types.size() << " types, " << circles
            << " circles, cell " << as.cell_x << " x " << as.cell_y << " m (" << as.boundary << "), solid fraction "
            << as.report.solid_fraction << ", " << as.report.seconds << " s\n";
  if (!as.report.overlap_rule.empty())
    std::cout << "swap: " << as.report.swap_overlapping_pairs << " overlapping pairs (largest "
              << as.report.swap_max_overlap * 1e3 << " mm), rule " << as.report.overlap_rule << ", expansion "
              << as.report.expansion << "\n";
  for (const AssemblyShare& sh : as.report.shares)
    std::cout << "shape " << sh.name << ": " << sh.grains << " grains, number fraction " << sh.number_fraction
              << ", mass fraction " << sh.mass_fraction << " (target " << sh.target << " by " << as.report.fraction_by
              << ")\n";
}

}  // namespace

void register_shapes_command(CLI::App& app) {
  auto args = std::make_shared<ShapesArgs>();
  CLI::App* shapes = app.add_subcommand("shapes", "grain outlines, circle decompositions, shape metrics, assemblies");
  shapes->require_subcommand(1);

  CLI::App* gen = shapes->add_subcommand("generate", "write the 16-grain outline library (3 series) and metrics.csv");
  gen->add_option("--seed", args->seed, "library seed")->capture_default_str();
  gen->add_option("--out", args->out_dir, "output directory")->capture_default_str();
  gen->add_option("--preset", args->preset,
                  "outline generator: default (5-9 vertices, corners >= 70 deg, convex-ish; cases/shapes) or sharp "
                  "(4-6 vertices, corners >= 45 deg, convexity 0.80-0.95; cases/shapes_sharp)")
      ->check(CLI::IsMember({"default", "sharp"}))
      ->capture_default_str();
  gen->add_option("--svg", args->svg, "also draw all outlines (SVG)");
  gen->callback([args] {
    guarded([&] {
      check_shapes_outputs(*args, "--out");
      int n = write_library(args->out_dir, args->seed, generator_preset(args->preset));
      std::cout << "wrote " << n << " outlines, metrics.csv and README.md to " << args->out_dir << "\n";
      if (!args->svg.empty()) {
        std::vector<ShapePanel> panels;
        for (int i = 0; i < kLibraryTypes; ++i)
          for (const std::string& s : kSeries) {
            Outline o = read_outline(std::filesystem::path(args->out_dir) / library_file(i, s));
            panels.push_back({o.vertices, {}, library_name(i) + " " + s});
          }
        write_shapes_svg(panels, 6, args->svg);
      }
    });
  });

  auto add_inputs = [args](CLI::App* sub) {
    sub->add_option("files", args->outline_files, "outline files, as --outline");
    sub->add_option("--outline", args->outlines, "outline files (.csv/.txt vertex lists, .svg paths)");
    sub->add_option("--library", args->library, "outline library directory (all 16 grains)");
    sub->add_option("--series", args->series, "with --library: high, medium, round or all")
        ->check(CLI::IsMember({"high", "medium", "round", "all"}))
        ->capture_default_str();
    sub->add_option("--table", args->table, "CSV table to write (default: stdout)");
    sub->add_option("--svg", args->svg, "SVG picture of the outlines (and circles)");
    sub->add_option("--columns", args->columns, "panels per row in the picture")->capture_default_str();
  };

  CLI::App* dec = shapes->add_subcommand("decompose", "outline -> circles; report circles, area ratio, Hausdorff, radii, metrics");
  add_inputs(dec);
  dec->add_option("--fidelity", args->decomposition.tolerance, "target Hausdorff distance / d_eq")
      ->check(CLI::Range(0.002, 0.2))
      ->capture_default_str();
  dec->add_option("--min-radius", args->decomposition.min_radius, "smallest circle radius / d_eq")
      ->check(CLI::Range(0.002, 0.5))
      ->capture_default_str();
  dec->add_option("--max-circles", args->decomposition.max_circles, "circle budget (0 = none)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  dec->add_option("--method", args->decomposition.method,
                  "greedy (Hausdorff-bounded area cover) or corners (corner circles of the outline's own radius, "
                  "tightened until roundness, angularity and convexity are kept)")
      ->check(CLI::IsMember({"greedy", "corners"}))
      ->capture_default_str();
  dec->add_option("--descriptor-tolerance", args->decomposition.descriptor_tolerance,
                  "relative error allowed on the clump's roundness, angularity and convexity")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  dec->callback([args] { guarded([&] { run_decompose(*args, true); }); });

  CLI::App* mea = shapes->add_subcommand("measure", "shape metrics of outlines (area, d_eq, elongation, convexity, roundness, angularity)");
  add_inputs(mea);
  mea->callback([args] { guarded([&] { run_decompose(*args, false); }); });

  register_from_image_command(*shapes);

  CLI::App* asmb = shapes->add_subcommand("assembly", "build the assembly of a scene's [assembly] table; save CSV and SVG");
  asmb->add_option("scene", args->scene, "scene file (TOML) with an [assembly] table")->required();
  asmb->add_option("--out", args->assembly_out, "grains CSV to write (types go to <stem>.types.csv)");
  asmb->add_option("--svg", args->svg, "SVG picture of the assembly (scale bar, a legend per shape entry)");
  asmb->add_option("--png", args->png, "the same picture as PNG (200 dpi; needs rsvg-convert)");
  asmb->callback([args] {
    guarded([&] {
      check_shapes_outputs(*args);
      toml::table t = assembly_table(args->scene);
      std::filesystem::path dir = std::filesystem::path(args->scene).parent_path();
      Assembly as = build_assembly(t, dir.empty() ? "." : dir, args->scene);
      print_assembly(as);
      if (!args->assembly_out.empty()) write_assembly_csv(as, args->assembly_out);
      if (!as.save_to.empty()) write_assembly_csv(as, as.save_to);
      write_assembly_pictures(as, *args);
    });
  });

  CLI::App* pic = shapes->add_subcommand("picture", "SVG of a saved assembly (grains CSV + .types.csv)");
  pic->add_option("assembly", args->assembly_in, "saved grains CSV")->required();
  pic->add_option("--svg", args->svg, "SVG to write");
  pic->add_option("--png", args->png, "PNG to write (the same picture, 200 dpi; needs rsvg-convert)");
  pic->callback([args] {
    guarded([&] {
      if (args->svg.empty() && args->png.empty()) throw InputError("", "--svg", "give --svg FILE and/or --png FILE");
      check_shapes_outputs(*args);
      Assembly as = read_assembly_csv(args->assembly_in, "");
      write_assembly_pictures(as, *args);
    });
  });

  CLI::App* keys = shapes->add_subcommand(
      "keys", "print the [assembly] and [[assembly.shape]] keys (name, type, unit, default, bounds) as Markdown");
  keys->callback([] {
    auto table = [](const std::vector<AssemblyKey>& rows) {
      std::cout << "| key | type | unit | default | bounds | meaning |\n|---|---|---|---|---|---|\n";
      for (const AssemblyKey& k : rows)
        std::cout << "| `" << k.name << "` | " << k.type << " | " << k.unit << " | " << k.default_value << " | "
                  << k.bounds << " | " << k.meaning << " |\n";
    };
    table(assembly_keys());
    std::cout << "\n[[assembly.shape]] entries:\n\n";
    table(assembly_shape_keys());
  });
}

}  // namespace clump2d
