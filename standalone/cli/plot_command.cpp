#include "plot_command.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace clump2d {

namespace {
struct PlotArgs {
  std::vector<std::string> runs;
  std::string out;
  std::string python = "/usr/bin/python3.11";
};
}  // namespace

void register_plot_command(CLI::App& app) {
  auto args = std::make_shared<PlotArgs>();
  CLI::App* pl = app.add_subcommand("plot", "PNG plots of sin(phi_mob) and eps_v against eps_a of biaxial run directories");
  pl->add_option("run_dir", args->runs, "run directories (with series.csv)")->required();
  pl->add_option("--out", args->out, "directory for the PNGs (default: the first run directory)");
  pl->add_option("--python", args->python, "interpreter with matplotlib");
  pl->callback([args] {
    // The script sits in the source tree (CLUMP2D_SOURCE_DIR); CLUMP2D_PLOT_SCRIPT overrides it
    // for an installed binary.
    const char* env = std::getenv("CLUMP2D_PLOT_SCRIPT");
    const std::string script = env ? env : std::string(CLUMP2D_SOURCE_DIR) + "/validation/plot_run.py";
    if (!std::filesystem::exists(script)) {
      std::cerr << "clump2d: error: plot script not found: " << script << " (set CLUMP2D_PLOT_SCRIPT)\n";
      throw CLI::RuntimeError(1);
    }
    std::vector<std::string> argv_s = {args->python, script};
    for (const std::string& r : args->runs) argv_s.push_back(r);
    if (!args->out.empty()) {
      argv_s.push_back("--out");
      argv_s.push_back(args->out);
    }
    // fork/exec rather than system(): no shell, so run paths need no quoting.
    std::vector<char*> argv;
    for (std::string& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execv(argv[0], argv.data());
      std::cerr << "clump2d: error: cannot run " << argv[0] << "\n";
      ::_exit(127);
    }
    int status = 0;
    if (pid < 0 || ::waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw CLI::RuntimeError(1);
  });
}

}  // namespace clump2d
