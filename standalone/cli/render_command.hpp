// `clump2d render RUN_DIR (--frame N | --all | --list) [--out DIR] [--color-by FIELD] ...`: PNG
// frames of a run's VTK output without a display (grains coloured by a field, contact forces as
// lines of width proportional to |f|, walls and the periodic cell), and an MP4 of them when
// ffmpeg is installed; drawn by validation/render_run.py with Debian's matplotlib and VTK under
// /usr/bin/python3.11 (docs/visualisation.md).
#pragma once

#include <CLI/CLI.hpp>

namespace clump2d {

void register_render_command(CLI::App& app);

}  // namespace clump2d
