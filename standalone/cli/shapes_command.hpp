// `clump2d shapes ...`: generate the outline library, decompose outlines into circles, measure
// shapes, build assemblies from a scene's [assembly] table, and draw pictures (CSV + SVG).
#pragma once

#include <CLI/CLI.hpp>

namespace clump2d {

void register_shapes_command(CLI::App& app);

}  // namespace clump2d
