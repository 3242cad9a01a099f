// The scene as a Python dict of numpy arrays (copies): what clump2d.read_scene and
// Simulation.state() return, and what the YADE driver builds its scene from.
#pragma once

#include <pybind11/pybind11.h>

#include "run/scene_reader.hpp"

namespace clump2d::py_module {

pybind11::dict scene_dict(const LoadedScene& ls);
// The engines' summaries merged into one dict, as summary.json carries them.
pybind11::dict engine_summaries(const Scene& s);

}  // namespace clump2d::py_module
