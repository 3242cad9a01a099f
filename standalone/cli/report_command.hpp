// `clump2d report CAMPAIGN_DIR [--out DIR] [--cases DIR]`: the paper campaign's report (Tables 2-5
// beside the paper's values, Figures 7-14, the trend checks, the assembly pictures) as Markdown,
// HTML and JSON, written by validation/campaign/report.py (the Snakemake workflow's last rule runs
// the same script) under /usr/bin/python3.11.
#pragma once

#include <CLI/CLI.hpp>

namespace clump2d {

void register_report_command(CLI::App& app);

}  // namespace clump2d
