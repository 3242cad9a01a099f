// Reading the [assembly] table (internal to standalone/shapes): the context that names the scene
// file and the key in every error, typed getters with bounds, path resolution, and the options of
// the generation keys (read_options). build_assembly (assembly.cpp) and the [[assembly.shape]]
// reader (assembly_mixture.cpp) share them, so both report errors the same way.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <toml++/toml.h>
#include <utility>
#include <vector>

#include "core/input_error.hpp"
#include "shapes/assembly.hpp"
#include "shapes/decompose.hpp"

namespace clump2d {

// Errors name "assembly." + prefix + key: prefix is "" for [assembly] itself and "shape[2]." inside
// the third [[assembly.shape]] entry (0-based, like grain[i] and engine[i] of the scene reader).
struct Context {
  std::string file;
  std::filesystem::path scene_dir;
  std::string prefix;
  InputError error(const std::string& key, const std::string& reason) const {
    return InputError(file, "assembly." + prefix + key, reason);
  }
  Context within(const std::string& sub_prefix) const { return {file, scene_dir, prefix + sub_prefix}; }
};

std::string fmt(double v);

// A path key: absolute, else relative to the scene directory, else to the data directory.
std::filesystem::path resolve(const Context& ctx, const std::string& key, const std::string& text, bool must_exist);

double get_double(const Context& ctx, const toml::table& t, const char* key, double def, double lo, double hi,
                  bool lo_open = false);
long get_int(const Context& ctx, const toml::table& t, const char* key, long def, long lo, long hi);
std::string get_choice(const Context& ctx, const toml::table& t, const char* key, const std::string& def,
                       const std::vector<std::string>& choices);
std::string get_string(const Context& ctx, const toml::table& t, const char* key);

// Every key of t must be a row of `keys`, else an error listing the valid ones.
void check_known_keys(const Context& ctx, const toml::table& t, const std::vector<AssemblyKey>& keys);

// The generation keys of [assembly] (everything but file, from, save and the shape entries).
struct Options {
  std::filesystem::path shapes_dir;
  std::string shapes_dir_text = "cases/shapes";
  std::string series = "high";
  std::vector<std::string> shapes;
  DecompositionOptions decomposition;
  int count = 1000;
  std::vector<std::pair<double, double>> gsd;  // (d in m, fraction passing)
  std::string sizing = "gsd";
  double size_step = 0.05;
  double solid_fraction = 0.40;
  double aspect = 1.0;
  std::string boundary = "periodic";
  std::string region = "box";
  std::uint64_t seed = 1;
  long max_attempts = 20000;
  std::string overlap_rule = "expand";
};

// With [[assembly.shape]] entries (`mixture`), the library keys series, shapes and shapes_dir are
// refused and the library is not looked up; the decomposition keys become the entries' defaults.
Options read_options(const Context& ctx, const toml::table& t, bool mixture);

}  // namespace clump2d
