#include "python_script.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "core/data_dir.hpp"

namespace clump2d {

std::string repository_script(const std::string& relative, const char* env_override) {
  const char* env = std::getenv(env_override);
  const std::string script = env ? env : data_path("validation/" + relative).string();
  if (!std::filesystem::exists(script)) {
    std::cerr << "clump2d: error: script not found: " << script << " (data directory: " << data_dir_text()
              << "; set " << env_override << " to the script, or CLUMP2D_DATA_DIR to the data directory)\n";
    throw CLI::RuntimeError(1);
  }
  return script;
}

int run_program(const std::vector<std::string>& args) {
  std::vector<std::string> argv_s = args;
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
  if (pid < 0 || ::waitpid(pid, &status, 0) < 0 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

void run_python_script(const std::string& python, const std::string& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv_s = {python, script};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  const int code = run_program(argv_s);
  // A script that exits 2 refused its input (it named the file on stderr): bad input, as ours.
  if (code == 2) throw CLI::RuntimeError(2);
  if (code != 0) throw CLI::RuntimeError(1);
}

}  // namespace clump2d
