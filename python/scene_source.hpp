// Where a Python scene comes from: clump2d.read_scene(source) and clump2d.Simulation(source) take
//   - a path (str or os.PathLike) to a scene file;
//   - a TOML string (a str with a newline or an '='), parsed as the file would be;
//   - a dict with the scene file's structure ({"scene": {...}, "engine": [{...}, ...], ...}),
//     written to TOML text (scene_toml) and parsed as that text.
// Relative paths inside a string or dict scene (outlines, assembly files) resolve against
// base_dir, the working directory by default; a file's against its own directory. Errors are
// InputError (clump2d.InputError) with file "<TOML string>" or "<dict>" and the key.
#pragma once

#include <pybind11/pybind11.h>

#include <string>
#include <toml++/toml.h>

#include "run/scene_reader.hpp"

namespace clump2d::py_module {

LoadedScene load_scene_source(pybind11::handle source, const std::string& base_dir);
// The TOML text of a dict scene (what load_scene_source parses, and hashes as case_sha256).
std::string scene_toml(pybind11::handle scene);
// A dict of values as a TOML table (the same conversion); errors name `origin` and key_prefix + key.
toml::table scene_table(pybind11::handle dict, const std::string& origin, const std::string& key_prefix);

}  // namespace clump2d::py_module
