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
};

// The grains file alone (cell, boundary, series from its '#' lines; rows by header name).
// Errors: InputError(file, "", reason).
SavedGrains read_grains_file(const std::filesystem::path& file);

}  // namespace clump2d
