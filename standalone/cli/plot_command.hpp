// `clump2d plot RUN_DIR [RUN_DIR ...] [--out DIR]`: PNG plots of sin(phi_mob) and eps_v against
// eps_a for the shear stage of biaxial runs, drawn by validation/plot_run.py with Debian's
// matplotlib under /usr/bin/python3.11 (the interpreter YADE uses).
#pragma once

#include <CLI/CLI.hpp>

namespace clump2d {

void register_plot_command(CLI::App& app);

}  // namespace clump2d
