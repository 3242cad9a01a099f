#include "plot_command.hpp"

#include <memory>
#include <string>
#include <vector>

#include "python_script.hpp"

namespace clump2d {

namespace {
struct PlotArgs {
  std::vector<std::string> runs, labels;
  std::string out, panels, smooth, format;
  std::string python = "/usr/bin/python3.11";
};
}  // namespace

void register_plot_command(CLI::App& app) {
  auto args = std::make_shared<PlotArgs>();
  CLI::App* pl = app.add_subcommand(
      "plot", "figures of run directories: a biaxial run's sin(phi_mob), eps_v, q against eps_a and p-q path; any run's "
              "energy ledger, coordination, stresses and unbalanced ratio against time (PNG 300 dpi, SVG, PDF)");
  pl->add_option("run_dir", args->runs, "run directories (with series.csv)")->required();
  pl->add_option("--out", args->out, "directory for the figures (default: the first run directory)");
  pl->add_option("--label", args->labels, "legend entry of each run, once per run in order")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  pl->add_option("--panels", args->panels,
                 "comma-separated panels: sin_phi, eps_v, q, pq (biaxial), energy, coordination, stress, unbalanced; two or "
                 "more also give panels.<ext>, one figure");
  pl->add_option("--smooth", args->smooth, "centred moving average over N rows (odd; default 1, none)");
  pl->add_option("--format", args->format, "comma-separated: png, svg, pdf (default png,svg)");
  pl->add_option("--python", args->python, "interpreter with matplotlib");
  pl->callback([args] {
    std::vector<std::string> rest = args->runs;
    for (const std::string& l : args->labels) rest.insert(rest.end(), {"--label", l});
    // Checks are the script's (exit 2 naming the option), so that CLI and script agree.
    for (const auto& [flag, value] : {std::pair<const char*, const std::string&>{"--out", args->out},
                                      {"--panels", args->panels},
                                      {"--smooth", args->smooth},
                                      {"--format", args->format}})
      if (!value.empty()) rest.insert(rest.end(), {flag, value});
    run_python_script(args->python, repository_script("plot_run.py", "CLUMP2D_PLOT_SCRIPT"), rest);
  });
}

}  // namespace clump2d
