// Shared by the hostile-input corpus (tests/test_cli_hostile.cpp, tests/test_cli_hostile_state.cpp):
// runs the real `clump2d` binary on one case under a time limit and checks its exit code, message
// and what it wrote. $CLUMP2D_HOSTILE_BINARY runs the corpus against another build (e.g. an older
// commit's, to see which guards it lacks).
#pragma once

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hostile {

namespace fs = std::filesystem;

inline const fs::path kSource = CLUMP2D_SOURCE_DIR;
inline const fs::path kCorpus = kSource / "cases" / "tests" / "hostile";

inline fs::path binary() {
  const char* e = std::getenv("CLUMP2D_HOSTILE_BINARY");
  return e && *e ? fs::path(e) : fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d";
}

// A case that hangs (a pipe read, a zero device) is killed after this long and fails.
constexpr int kTimeLimitS = 30;
// An input error must be found before any real work: every exit-2 case uses at most this much CPU
// (s, user + system of the binary and its shell). CPU, not wall time: on a loaded 2-core machine a
// 0.8 s refusal can take over 2 s of wall time, while a refusal that did the work would take minutes
// of CPU either way.
constexpr double kInputErrorS = 2.0;

// CPU seconds (user + system) of the reaped children of this process so far.
inline double children_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return s(u.ru_utime) + s(u.ru_stime);
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

inline void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// Runs of whitespace as one space, so that a fragment can be matched across pretty-printed lines.
inline std::string squashed(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool space = c == ' ' || c == '\n' || c == '\t' || c == '\r';
    if (space && (out.empty() || out.back() == ' ')) continue;
    out += space ? ' ' : c;
  }
  return out;
}

// Built by appending: "'" + s trips GCC 12's -Wrestrict false positive.
inline std::string quoted(const fs::path& p) {
  std::string q(1, '\'');
  q += p.string();
  q += '\'';
  return q;
}

struct Result {
  int code = -1;  // exit code; 128 + signal when killed
  std::string out, err;
  double seconds = 0.0;      // wall
  double cpu_seconds = 0.0;  // user + system of the command (children_cpu_seconds)
};

// `args` follows the binary on a shell command line (quote paths with quoted()); `env` is prepended.
inline Result run_clump2d(const std::string& args, const fs::path& work, const std::string& env = "") {
  fs::create_directories(work);
  const fs::path so = work / "stdout", se = work / "stderr";
  const std::string cmd = env + (env.empty() ? "" : " ") + "timeout -s KILL " + std::to_string(kTimeLimitS) + " " +
                          quoted(binary()) + " " + args + " >" + quoted(so) + " 2>" + quoted(se) + " </dev/null";
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = children_cpu_seconds();
  const int status = std::system(cmd.c_str());
  Result r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_seconds = children_cpu_seconds() - cpu0;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(so);
  r.err = slurp(se);
  return r;
}

struct Expect {
  Expect() = default;
  Expect(int c, std::string k, std::string r, fs::path o = {})
      : code(c), key(std::move(k)), reason(std::move(r)), out(std::move(o)) {}
  int code = 2;
  std::string key;     // the key the message names ("" = none)
  std::string reason;  // a fragment of the message (stderr; stdout when code is 0)
  fs::path out;        // an output directory that must not exist after an exit-2 case ("" = none)
};

// One line per case for the log, and the slowest case.
struct Log {
  std::vector<std::pair<double, std::string>> rows;
  void add(const std::string& name, const std::string& how, const Result& r) {
    std::string first = r.code == 0 ? r.out : r.err;
    first = first.substr(0, first.find('\n'));
    if (first.size() > 150) first = first.substr(0, 150) + "...";
    rows.push_back({r.seconds, name});
    std::printf("%-34s exit %3d %6.2f s  [%s]  %s\n", name.c_str(), r.code, r.seconds, how.c_str(), first.c_str());
  }
  void summary(const char* what) const {
    if (rows.empty()) return;
    const auto slowest = std::max_element(rows.begin(), rows.end());
    std::printf("%s: %zu cases, slowest %s (%.2f s)\n", what, rows.size(), slowest->second.c_str(), slowest->first);
  }
};

inline void check(const std::string& name, const Result& r, const Expect& e) {
  SCOPED_TRACE(name);
  EXPECT_EQ(r.code, e.code) << "stderr: " << r.err << "\nstdout: " << r.out.substr(0, 400);
  const std::string& text = e.code == 0 ? r.out : r.err;
  EXPECT_TRUE(text.find(e.reason) != std::string::npos || squashed(text).find(e.reason) != std::string::npos)
      << "'" << e.reason << "' not in:\n" << text.substr(0, 2000);
  if (!e.key.empty()) {
    EXPECT_NE(r.err.find("key '" + e.key + "'"), std::string::npos) << r.err;
  }
  if (e.code == 2) {
    EXPECT_LT(r.cpu_seconds, kInputErrorS) << "an input error must be found before any real work (CPU s; wall "
                                           << r.seconds << " s)";
    // Our own errors are one line; CLI11's usage errors add "Run with --help for more information."
    if (r.err.rfind("clump2d: error:", 0) == 0) {
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    if (!e.out.empty()) {
      EXPECT_FALSE(fs::exists(e.out)) << "an input error must not create " << e.out;
    }
  }
}

// mknod was refused (not root: EPERM): the case is skipped with this reason, never run against the
// machine's own device instead.
struct NodeRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A zero device of the case's own at `at` (char 1,5: endless NUL bytes when read), made inside the
// case's temporary directory. Never the machine's own device: sessions and CI run as root, and a
// test must not depend on, or be able to damage, the host's device files.
inline fs::path zero_device(const fs::path& at) {
  if (::mknod(at.c_str(), S_IFCHR | 0666, makedev(1, 5)) != 0) {
    throw NodeRefused("mknod " + at.string() + " c 1 5: " + std::strerror(errno));
  }
  struct stat st {};
  if (::stat(at.c_str(), &st) != 0 || !S_ISCHR(st.st_mode) || major(st.st_rdev) != 1 || minor(st.st_rdev) != 5) {
    throw std::runtime_error(at.string() + " is not the character device 1,5 just made");
  }
  return at;
}

// A scratch directory per test binary run.
inline fs::path scratch(const std::string& tag) {
  const fs::path p = fs::temp_directory_path() / ("clump2d_hostile_" + tag + "_" + std::to_string(::getpid()));
  return p;
}

// Collider, law and integrator, in that order.
inline const std::string kEngines =
    "\n[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = 1e7\nks = 1e7\nmu = 0.5\n"
    "[[engine]]\ntype = \"leapfrog\"\n";

// The two-disc scene most dynamic cases start from: fixed dt well below the stability limit.
inline std::string two_discs() {
  return "[scene]\nsteps = 10\ndt = 1e-6\n\n[[grain]]\nelements = [[0.0, 0.0, 0.01]]\n[[grain]]\nelements = [[0.03, 0.0, 0.01]]\n" +
         kEngines;
}

}  // namespace hostile
