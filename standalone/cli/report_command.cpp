#include "report_command.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "python_script.hpp"

namespace clump2d {

namespace {
struct ReportArgs {
  std::string results;
  std::string out;
  std::string cases;
  std::string python = "/usr/bin/python3.11";
};
}  // namespace

void register_report_command(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* rp = app.add_subcommand(
      "report", "the campaign report (Tables 2-5, Figures 7-14, trend checks) of a campaign results directory");
  rp->add_option("campaign_dir", args->results, "results directory of validation/campaign (runs/, compare/, cases/)")
      ->required();
  rp->add_option("--out", args->out, "report directory (default CAMPAIGN_DIR/report)");
  rp->add_option("--cases", args->cases, "directory with the campaign's manifest.json (default CAMPAIGN_DIR/cases)");
  rp->add_option("--python", args->python, "interpreter with numpy and matplotlib");
  rp->callback([args] {
    namespace fs = std::filesystem;
    // Check the input here, so that a wrong path gets one line naming it (not a Python traceback).
    const fs::path manifest = (args->cases.empty() ? fs::path(args->results) / "cases" : fs::path(args->cases)) / "manifest.json";
    if (!fs::is_directory(args->results)) {
      std::cerr << "clump2d: error: report: campaign directory " << args->results << ": not a directory\n";
      throw CLI::RuntimeError(2);
    }
    if (!fs::exists(manifest)) {
      std::cerr << "clump2d: error: report: " << manifest.string()
                << ": missing (not a campaign results directory; run the workflow in validation/campaign first)\n";
      throw CLI::RuntimeError(2);
    }
    std::vector<std::string> rest = {args->results};
    if (!args->out.empty()) rest.insert(rest.end(), {"--out", args->out});
    if (!args->cases.empty()) rest.insert(rest.end(), {"--cases", args->cases});
    run_python_script(args->python, repository_script("campaign/report.py", "CLUMP2D_REPORT_SCRIPT"), rest);
    std::cout << "report written to " << (args->out.empty() ? (fs::path(args->results) / "report").string() : args->out)
              << " (report.md, report.html, report.json, figures)\n";
  });
}

}  // namespace clump2d
