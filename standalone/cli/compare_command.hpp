// `clump2d compare RUN_DIR... [--tolerance FILE] [--out DIR]`: compares the shear stage of two or
// more biaxial runs (native, YADE, LIGGGHTS: anything that writes series.csv with the columns
// stage, eps_a, eps_v, sin_phi). Curves are resampled on a common eps_a grid; per pair it reports
// the differences in peak sin(phi), eps_a at the peak, RMS and max of delta sin(phi) and delta eps_v,
// dilation at 18 % (or at the largest common eps_a), residual phi. Runs with the same engine label
// (summary.json "engine"; YADE's "version" = "yade ..."; none = "native"; or LABEL=DIR on the
// command line) form, with --ensembles, an ensemble: mean curve and band (mean +- k sd), and
// ensemble means are compared against the band. Writes runs.csv, pairs.csv, groups.csv, curves.csv, compare.md,
// compare.json and, through validation/plot_compare.py, overlay PNGs. Exit 1 when a tolerance
// from --tolerance fails, 2 on bad input. The tolerance file format is in validation/README_compare.md.
#pragma once

#include <CLI/CLI.hpp>

namespace clump2d {

void register_compare_command(CLI::App& app);

}  // namespace clump2d
