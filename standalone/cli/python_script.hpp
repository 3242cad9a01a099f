// Runs one of the repository's Python scripts (plots, the campaign report) under Debian's
// /usr/bin/python3.11 (the interpreter YADE and matplotlib live in), for the CLI's plot and report
// subcommands.
#pragma once

#include <string>
#include <vector>

namespace clump2d {

// Path of validation/<relative> in the data root (core/data_dir.hpp: <prefix>/share/clump2d for an
// installed binary, the source tree for a build-tree one), or $<env_override> when set; throws
// CLI::RuntimeError(1) with a message when the script is missing.
std::string repository_script(const std::string& relative, const char* env_override);

// fork/exec of argv[0] (a path; no shell, so arguments need no quoting) and wait: its exit code,
// 127 when it cannot be run, -1 when it did not exit normally.
int run_program(const std::vector<std::string>& argv);

// run_program(python, script, args...); throws CLI::RuntimeError(2) when the script exits 2 (it
// refused its input) and CLI::RuntimeError(1) for any other code but 0.
void run_python_script(const std::string& python, const std::string& script, const std::vector<std::string>& args);

}  // namespace clump2d
