// `clump2d export SCENE [--from STATE] --out FILE.json`: the scene as built (grains with their exact
// disc-union mass, inertia and centroid; elements in world and body frames; cell, walls, engines
// with every parameter value, touching contacts with their tangential history) as JSON, so that
// the cross-engine generators (validation/liggghts, validation/yade) map exactly what the native
// engine runs instead of recomputing geometry or re-generating assemblies.
#pragma once

#include <CLI/CLI.hpp>

namespace clump2d {

void register_export_command(CLI::App& app);

}  // namespace clump2d
