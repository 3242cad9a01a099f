// clump2d command line: run scenes, list and document engines, and the shape tools.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "clump2d_build_info.hpp"  // generated: CLUMP2D_GIT_COMMIT
#include "core/data_dir.hpp"
#include "core/input_error.hpp"
#include "core/parallel.hpp"
#include "core/registry.hpp"
#include "core/state_io.hpp"
#include "run/engine_registry.hpp"
#include "run/run_outputs.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"
#include "shapes/assembly.hpp"
#include "bench_command.hpp"
#include "compare_command.hpp"
#include "export_command.hpp"
#include "plot_command.hpp"
#include "render_command.hpp"
#include "report_command.hpp"
#include "shapes_command.hpp"

using namespace clump2d;

namespace {

int print_help(const std::string& engine) {
  if (engine.empty()) {
    std::cout << "Engines a scene may list ([[engine]] type = \"...\"), by category:\n";
    for (const EngineInfo& e : engine_registry())
      std::cout << "  " << e.name << " [" << e.category << "]  " << e.doc << "\n      counterpart: " << e.counterpart
                << "\n";
    std::cout << "\n`clump2d help ENGINE` prints an engine's parameters; `clump2d help scene` the scene sections "
                 "([scene], [cell], [[wall]], [[grain]], [assembly], [[assembly.shape]]).\n";
    return 0;
  }
  if (engine == "scene") {
    std::cout << "[scene]\n" << format_param_table(scene_section_specs()) << "\n[cell]\n"
              << format_param_table(cell_section_specs()) << "\n[[wall]]\n" << format_param_table(wall_section_specs())
              << "\n[[grain]]  (elements = [[x, y, r], ...] in metres, world frame; required)\n"
              << format_param_table(grain_section_specs())
              << "\n[assembly]  (shaped grains: generated from the outline library or [[assembly.shape]] entries, "
                 "loaded with file, or swapped with from; standalone/shapes/README.md)\n"
              << format_assembly_keys(assembly_keys())
              << "\n[[assembly.shape]]  (one entry of a mixture: an own outline or a disc, and its fraction)\n"
              << format_assembly_keys(assembly_shape_keys());
    return 0;
  }
  const EngineInfo* e = find_engine(engine);
  if (!e) {
    std::cerr << "clump2d: unknown engine '" << engine << "'; valid engines:";
    for (const EngineInfo& row : engine_registry()) std::cerr << " " << row.name;
    std::cerr << "\n";
    return 2;
  }
  std::cout << e->name << " [" << e->category << "]: " << e->doc << "\n  counterpart: " << e->counterpart
            << "\nparameters:\n" << format_param_table(e->params());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"clump2d: 2-D DEM of grains as rigid clumps of overlapping circles"};
  app.require_subcommand(1);
  // The version, the commit the build was configured from, and where the data is read from: the
  // three things a bug report needs to tell two installations apart.
  app.set_version_flag("--version", [] {
    return std::string("clump2d ") + CLUMP2D_VERSION + " (commit " + CLUMP2D_GIT_COMMIT + ")\ndata: " + data_dir_text();
  });

  auto* run = app.add_subcommand("run",
                                 "run a scene file; writes series.csv, summary.json, snapshots into --out. Exit codes: 0 "
                                 "valid result, 2 input error, 3 numerical failure, 4 invalid result (a stage missed its "
                                 "criterion), 5 output write failed, 130/143 interrupted (docs/exit-codes.md)");
  std::string scene_path, out_dir = "out", from_state;
  bool dry_run = false, resume = false, quiet = false, no_bar = false;
  run->add_option("scene", scene_path, "scene file (TOML)")->required();
  run->add_option("--out", out_dir, "output directory");
  run->add_flag("--dry-run", dry_run,
                "validate the scene, set up its engines and print the pipeline it builds; run and write nothing");
  auto* from_opt = run->add_option("--from", from_state, "start from a saved state (grains, cell, walls, contacts)");
  run->add_flag("--resume", resume, "continue from the checkpoint in --out")->excludes(from_opt);
  run->add_flag("--quiet", quiet, "no progress output");
  run->add_flag("--no-bar", no_bar, "plain progress lines even on a terminal");
  int threads = 0;
  run->add_option("--threads", threads,
                  "threads for the step (OpenMP; results are bit-identical for any count; default 1 or "
                  "$CLUMP2D_THREADS)")
      ->check(CLI::Range(1, 1024));

  auto* help = app.add_subcommand("help", "list engines, or print one engine's parameters");
  std::string help_engine;
  help->add_option("engine", help_engine, "engine name, or `scene`");

  // Subcommands that live in their own files (each registers its options and callback).
  register_shapes_command(app);
  register_export_command(app);
  register_compare_command(app);
  register_plot_command(app);
  register_render_command(app);
  register_report_command(app);
  register_bench_command(app);

  // A command line CLI11 cannot parse is bad input like a bad scene: exit 2 (docs/exit-codes.md),
  // not CLI11's own codes 100-127. Subcommand bodies report through CLI::RuntimeError(code).
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitInput;
  }

  try {
    if (*help) return print_help(help_engine);
    if (*run) {
      LoadedScene loaded = read_scene_file(scene_path);
      if (dry_run) {
        // The state and engine setup too (a periodic protocol without a cell, a law without a
        // stiffness, ...): in memory only, nothing is written.
        if (!from_state.empty()) load_state_file(loaded.scene, from_state, StateUse::continue_run);
        if (resume)
          load_state_file(loaded.scene, std::filesystem::path(out_dir) / "checkpoint.state", StateUse::resume);
        setup_engines(loaded.scene, !resume);
        std::cout << "scene " << scene_path << ": " << loaded.scene.grains.size() << " grains, "
                  << loaded.scene.elements.size() << " elements, " << loaded.scene.walls.size() << " walls, "
                  << (loaded.scene.cell.periodic ? "periodic cell" : "no periodic cell") << "\npipeline:\n";
        for (std::size_t i = 0; i < loaded.pipeline.size(); ++i) std::cout << "  " << i + 1 << ". " << loaded.pipeline[i] << "\n";
        return 0;
      }
      if (threads > 0) set_step_threads(threads);
      RunOptions opt;
      opt.out_dir = out_dir;
      if (!from_state.empty()) opt.from_state = from_state;
      opt.resume = resume;
      opt.quiet = quiet;
      opt.progress = no_bar ? 0 : -1;
      const RunResult r = run_scene(loaded, opt);
      (r.exit_code == 0 ? std::cout : std::cerr) << (r.exit_code == 0 ? "" : "clump2d: ") << r.message << "\n";
      return r.exit_code;
    }
  } catch (const InputError& e) {
    std::cerr << "clump2d: error: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "clump2d: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
