// The CSV files of a saved assembly (write_assembly_csv, read_assembly_csv in assembly.hpp): the
// grains file (one row per grain: type, world centroid, angle) and its types file (one row per
// circle). Internal to standalone/shapes: build_assembly reads a grains file for `from`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace clump2d {

struct SavedGrain {
  int type = 0;
  std::string shape, series;
  double x = 0, y = 0, angle = 0, scale = 1;
};

struct SavedGrains {
  double cell_x = 0, cell_y = 0;
  std::string boundary = "periodic", series;
  std::vector<SavedGrain> grains;
  std::vector<std::string> notes;  // a mixture's "# mixture ..." and "# shape ..." lines, without "# "
};

// The grains file alone (cell, boundary, series from its '#' lines; rows by header name).
// Errors: InputError(file, "", reason).
SavedGrains read_grains_file(const std::filesystem::path& file);

// The file `[assembly] save` names (relative to the scene directory), checked at read time: refused
// (InputError naming the scene and assembly.save) when it or its types file is the scene file, an
// assembly the scene loads (`assembly_inputs`) or that assembly's types file, or a directory.
std::filesystem::path checked_save_target(const std::string& save, const std::filesystem::path& scene_dir,
                                          const std::string& scene_file,
                                          const std::vector<std::filesystem::path>& assembly_inputs);

}  // namespace clump2d
