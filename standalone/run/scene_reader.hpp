// Reads a scene file (TOML) into a Scene with its ordered engine list. Every problem is an
// InputError naming the file, the key and the reason; nothing is run or written on error.
//
// Sections: [scene] (global settings), [cell] (periodic cell), [[wall]], [[grain]] (grains given
// element by element), [assembly] (generated or saved assemblies of shaped grains, see
// standalone/shapes/README.md), [[engine]] (the effects, in order; `type` names the effect, the
// other keys are its parameters, see `clump2d help ENGINE`). docs/scene-format.md has the tables.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/params.hpp"
#include "core/scene.hpp"

namespace clump2d {

struct SceneSettings {
  std::string name;
  long long output_interval = 100;      // steps between series rows
  long long checkpoint_interval = 0;    // steps between checkpoints (0 = none)
  long long progress_interval = 0;      // steps between plain progress lines (0 = every ~10 %)
  bool snapshots = true;                // VTK + state at the end of each stage
  long long vtk_interval = 0;           // steps between VTK time-series frames (0 = none)
  bool spatial_grain_order = false;     // [scene] grain_order = "spatial" (also applied to a --from state)
};

struct Assembly;

struct LoadedScene {
  Scene scene;
  // The generated or loaded assembly, when the scene has one: the run directory records which
  // outline, fidelity and circle set every grain used (assembly.csv + assembly.types.csv).
  std::shared_ptr<const Assembly> assembly;
  SceneSettings settings;
  std::vector<std::string> pipeline;  // one line per engine: "type(key=value, ...)"
};

// Parses and validates; builds grains, walls, cell and engines (engines are not set up yet).
LoadedScene read_scene_file(const std::filesystem::path& path);
// Same from text already in memory (tests, the Python module); `origin` names it in errors.
LoadedScene read_scene_text(const std::string& text, const std::string& origin,
                            const std::filesystem::path& base_dir);

// The [scene], [cell], [[wall]] and [[grain]] key tables (for help and documentation).
std::vector<ParamSpec> scene_section_specs();
std::vector<ParamSpec> cell_section_specs();
std::vector<ParamSpec> wall_section_specs();
std::vector<ParamSpec> grain_section_specs();

}  // namespace clump2d
