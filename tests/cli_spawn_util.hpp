// Starting clump2d (or any program) as a child process, for the CLI tests that interrupt, limit or
// watch a run: stdout to /dev/null, stderr to a file, an optional setup in the child before exec
// (a resource limit, an environment variable).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace cli_spawn {

// Forks and execs argv[0] with argv; stderr goes to `err` (appended or truncated). in_child() runs
// in the child just before exec. Returns the child's pid.
template <class ChildSetup>
pid_t spawn(std::vector<std::string> argv, const std::filesystem::path& err, bool append_err, ChildSetup&& in_child) {
  std::fflush(nullptr);  // else the child flushes this process's buffered output again
  const pid_t pid = ::fork();
  if (pid == 0) {
    in_child();
    std::freopen("/dev/null", "w", stdout);
    std::freopen(err.c_str(), append_err ? "a" : "w", stderr);
    std::vector<char*> args;
    for (auto& s : argv) args.push_back(s.data());
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    std::_Exit(127);
  }
  return pid;
}

inline pid_t spawn(std::vector<std::string> argv, const std::filesystem::path& err, bool append_err) {
  return spawn(std::move(argv), err, append_err, [] {});
}

struct Exit {
  int code = -1;   // exit status, -1 if killed by a signal
  int signal = 0;  // the signal that killed it, 0 if it exited
};

inline Exit wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  Exit e;
  if (WIFEXITED(status)) e.code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
  return e;
}

}  // namespace cli_spawn
