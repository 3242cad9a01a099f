// Output integrity of `clump2d run` (label cli):
//   - a write that fails (here: the file-size limit, RLIMIT_FSIZE, with SIGXFSZ ignored as a shell
//     may leave it, so that write() fails with EFBIG) exits 5 and leaves nothing that looks
//     complete: no summary.json, no series.csv (it used to exit 0 with a truncated series.csv and a
//     complete summary.json);
//   - a run that fails in a directory that holds an earlier run leaves no old result looking
//     current (summary.json and series.csv of the earlier run are gone);
//   - a failure of the last write (summary.json) leaves the checkpoint and the partial series, so
//     that --resume, as exit code 5 promises, finishes the run byte-identical to an uninterrupted
//     one (it used to delete the series and keep the checkpoint: --resume was then refused);
//   - after a run, no temporary or partial file is left (checkpoints included).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_spawn_util.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kBinary = fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d";
const fs::path kRoot = fs::path(CLUMP2D_BINARY_DIR) / "test_cli_output_integrity";
const fs::path kScene = fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "tests" / "clumps_box.toml";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

// Runs clump2d with the given arguments; file_limit > 0 sets RLIMIT_FSIZE (bytes) in the child.
int run(const std::vector<std::string>& args, const fs::path& err, rlim_t file_limit = 0) {
  std::vector<std::string> a = {kBinary.string()};
  a.insert(a.end(), args.begin(), args.end());
  const pid_t pid = cli_spawn::spawn(std::move(a), err, false, [file_limit] {
    if (file_limit > 0) {
      ::signal(SIGXFSZ, SIG_IGN);
      struct rlimit lim{file_limit, file_limit};
      ::setrlimit(RLIMIT_FSIZE, &lim);
    }
  });
  return cli_spawn::wait_exit(pid).code;
}

TEST(CliOutputIntegrity, AFailedWriteExitsFiveAndLeavesNothingComplete) {
  const fs::path out = kRoot / "fsize";
  fs::remove_all(out);
  fs::create_directories(kRoot);
  // A row every 10 steps: the series grows to ~0.7 MB, so a 40 kB limit fails mid-run.
  std::string t = slurp(kScene);
  const std::size_t s = t.find("output_interval = 500");
  ASSERT_NE(s, std::string::npos);
  t.replace(s, 21, "output_interval = 10");
  const fs::path scene = kRoot / "fsize.toml";
  std::ofstream(scene) << t;
  const int code = run({"run", scene.string(), "--out", out.string(), "--quiet"}, kRoot / "fsize.stderr", 40000);
  const std::string err = slurp(kRoot / "fsize.stderr");
  EXPECT_EQ(code, 5) << err;
  EXPECT_NE(err.find("output failed"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "series.csv"));
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(CliOutputIntegrity, AFailedLastWriteCanBeResumedExactly) {
  std::string t = slurp(kScene);
  const std::size_t s = t.find("steps = 30000");
  ASSERT_NE(s, std::string::npos);
  t.replace(s, 13, "steps = 30000\ncheckpoint_interval = 7000");
  const fs::path scene = kRoot / "lastwrite.toml";
  fs::create_directories(kRoot);
  std::ofstream(scene) << t;
  const fs::path whole = kRoot / "lastwrite_whole", failed = kRoot / "lastwrite_failed";
  fs::remove_all(whole);
  fs::remove_all(failed);
  ASSERT_EQ(run({"run", scene.string(), "--out", whole.string(), "--quiet"}, kRoot / "lastwrite_whole.stderr"), 0);
  ::setenv("CLUMP2D_TEST_FAIL_SUMMARY_WRITE", "1", 1);
  const int code = run({"run", scene.string(), "--out", failed.string(), "--quiet"}, kRoot / "lastwrite_failed.stderr");
  ::unsetenv("CLUMP2D_TEST_FAIL_SUMMARY_WRITE");
  EXPECT_EQ(code, 5) << slurp(kRoot / "lastwrite_failed.stderr");
  EXPECT_FALSE(fs::exists(failed / "summary.json"));
  EXPECT_FALSE(fs::exists(failed / "series.csv"));
  EXPECT_TRUE(fs::exists(failed / "checkpoint.state"));
  EXPECT_TRUE(fs::exists(failed / ".series.csv.partial"));
  const fs::path resumed_err = kRoot / "lastwrite_resume.stderr";
  ASSERT_EQ(run({"run", scene.string(), "--out", failed.string(), "--quiet", "--resume"}, resumed_err), 0) << slurp(resumed_err);
  for (const char* f : {"series.csv", "summary.json"}) {
    ASSERT_TRUE(fs::exists(failed / f)) << f;
    EXPECT_EQ(slurp(failed / f), slurp(whole / f)) << f << " differs after --resume";
  }
}

TEST(CliOutputIntegrity, AFailedRunLeavesNoEarlierResultLookingCurrent) {
  const fs::path out = kRoot / "stale";
  fs::remove_all(out);
  fs::create_directories(kRoot);
  ASSERT_EQ(run({"run", kScene.string(), "--out", out.string(), "--quiet"}, kRoot / "stale1.stderr"), 0);
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  // The same directory, a run that blows up (200 x the scene's timestep).
  std::string text = slurp(kScene);
  const std::size_t at = text.find("[[engine]]");
  ASSERT_NE(at, std::string::npos);
  const fs::path bad = kRoot / "stale_bad.toml";
  std::ofstream(bad) << text;
  {
    // The scene's fixed dt (1e-5 s, omega dt <= 0.02) times 200: far past the limit of 2.
    std::string t = slurp(bad);
    const std::size_t s = t.find("dt = 1e-5");
    ASSERT_NE(s, std::string::npos) << "clumps_box.toml no longer has dt = 1e-5";
    t.replace(s, 9, "dt = 2e-3");
    std::ofstream(bad) << t;
  }
  const int code = run({"run", bad.string(), "--out", out.string(), "--quiet"}, kRoot / "stale2.stderr");
  EXPECT_EQ(code, 3) << slurp(kRoot / "stale2.stderr");
  EXPECT_FALSE(fs::exists(out / "summary.json")) << "the earlier run's summary survived a failed run";
  EXPECT_FALSE(fs::exists(out / "series.csv")) << "the earlier run's series survived a failed run";
  EXPECT_TRUE(fs::exists(out / "failure.json"));
}

TEST(CliOutputIntegrity, NoTemporaryOrPartialFileIsLeft) {
  const fs::path out = kRoot / "clean";
  fs::remove_all(out);
  fs::create_directories(kRoot);
  std::string t = slurp(kScene);
  const std::size_t s = t.find("[scene]");
  ASSERT_NE(s, std::string::npos);
  t.insert(s + 8, "checkpoint_interval = 500\n");
  const fs::path scene = kRoot / "clean.toml";
  std::ofstream(scene) << t;
  ASSERT_EQ(run({"run", scene.string(), "--out", out.string(), "--quiet"}, kRoot / "clean.stderr"), 0)
      << slurp(kRoot / "clean.stderr");
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string n = e.path().filename().string();
    EXPECT_EQ(n.find(".tmp."), std::string::npos) << n;
    EXPECT_NE(n, ".series.csv.partial");
    EXPECT_NE(n, "checkpoint.state");
  }
  EXPECT_TRUE(fs::exists(out / "summary.json"));
}

}  // namespace
