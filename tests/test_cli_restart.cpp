// Interruption and restart of the real `clump2d run` process (label cli):
//   - kill -9 mid-run (after at least one checkpoint exists), then `--resume`: series.csv is
//     byte-identical to an uninterrupted run of the same scene, and so is summary.json, whole (the
//     wall and CPU times, which differ run to run, are in timing.json beside it, which records
//     that the run was resumed);
//   - after the kill nothing half-written is left: no series.csv, no summary.json, only the
//     .series.csv.partial the rows accumulate in and the checkpoint (and at most the temporary
//     file of a checkpoint the kill interrupted, which is never read);
//   - the same with SIGINT: a clean exit 130 that writes the checkpoint, then --resume.
// The scene: 48 frictional dimer and trimer clumps falling under gravity in a wall box, with a
// dashpot, written by the test into its scratch directory.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_spawn_util.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kBinary = fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d";
constexpr long long kSteps = 300000, kCheckpoint = 20000;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

std::string scene_text() {
  std::ostringstream o;
  o.precision(17);
  o << "[scene]\nname = \"restart_box\"\ndensity = 1000.0\ndt = 1e-5\nsteps = " << kSteps
    << "\noutput_interval = 1000\ncheckpoint_interval = " << kCheckpoint << "\nsnapshots = false\n\n";
  const double L = 0.5, H = 0.8;
  const char* walls[4][3] = {{"left", "[0.0, 0.0]", "[1.0, 0.0]"},
                             {"right", "[0.5, 0.0]", "[-1.0, 0.0]"},
                             {"bottom", "[0.0, 0.0]", "[0.0, 1.0]"},
                             {"top", "[0.0, 0.8]", "[0.0, -1.0]"}};
  for (auto& w : walls) o << "[[wall]]\nname = \"" << w[0] << "\"\npoint = " << w[1] << "\nnormal = " << w[2] << "\n";
  (void)L;
  (void)H;
  // A 6 x 8 lattice, 0.07 m apart; dimers and trimers of 1.2 cm elements alternate. Velocities from
  // a fixed linear congruential sequence so the scene is the same every time.
  unsigned long long lcg = 12345;
  auto rnd = [&]() {
    lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(lcg >> 11) / 9007199254740992.0 - 0.5;
  };
  const double r = 0.012;
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 6; ++i) {
      const double x = 0.075 + 0.07 * i, y = 0.06 + 0.09 * j;
      o << "[[grain]]\nelements = [[" << x - 0.7 * r << ", " << y << ", " << r << "], [" << x + 0.7 * r << ", " << y
        << ", " << r << "]";
      if ((i + j) % 2) o << ", [" << x << ", " << y + 1.1 * r << ", " << r << "]";
      o << "]\nvelocity = [" << rnd() << ", " << rnd() << "]\nspin = " << 20.0 * rnd() << "\n";
    }
  o << "\n[[engine]]\ntype = \"verlet_collider\"\n"
       "[[engine]]\ntype = \"linear_spring\"\nkn = 1e6\nks = 1e6\nmu = 0.5\n"
       "[[engine]]\ntype = \"contact_dashpot\"\nzeta_n = 0.05\n"
       "[[engine]]\ntype = \"gravity\"\nacceleration = [0.0, -9.81]\n"
       "[[engine]]\ntype = \"leapfrog\"\n";
  return o.str();
}

// One scene file for every run (summary.json names the scene file, so the runs must share it); an
// output directory per run.
struct Fixture {
  fs::path dir, scene;
  Fixture(const std::string& name) {
    const fs::path root = fs::temp_directory_path() / ("clump2d_restart_" + std::to_string(::getpid()));
    scene = root / "scene.toml";
    if (!fs::exists(scene)) {
      fs::create_directories(root);
      std::ofstream(scene) << scene_text();
    }
    dir = root / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
};

pid_t start(const fs::path& scene, const fs::path& out, bool resume) {
  std::vector<std::string> a = {kBinary.string(), "run", scene.string(), "--out", out.string(), "--quiet"};
  if (resume) a.push_back("--resume");
  return cli_spawn::spawn(std::move(a), out.string() + ".stderr", true);
}

int wait_exit(pid_t pid, int* signal_no = nullptr) {
  const cli_spawn::Exit e = cli_spawn::wait_exit(pid);
  if (signal_no) *signal_no = e.signal;
  return e.code;
}

// Waits until `file` exists (the run wrote its first checkpoint); false if the run ended first.
bool poll_for(const fs::path& file, pid_t pid) {
  for (int i = 0; i < 60000; ++i) {
    if (fs::exists(file)) return true;
    int status;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

// The reference: the same scene run straight through, once for both tests.
const fs::path& reference() {
  static fs::path out;
  if (out.empty()) {
    static Fixture f("reference");
    out = f.dir / "out";
    const int code = wait_exit(start(f.scene, out, false));
    EXPECT_EQ(code, 0) << slurp(out.string() + ".stderr");
  }
  return out;
}

void interrupt_and_resume(int sig, const std::string& name) {
  ASSERT_TRUE(fs::exists(kBinary)) << "build the clump2d target first: " << kBinary;
  const fs::path ref = reference();
  ASSERT_TRUE(fs::exists(ref / "series.csv"));
  Fixture f(name);
  const fs::path out = f.dir / "out", checkpoint = out / "checkpoint.state";
  const pid_t pid = start(f.scene, out, false);
  ASSERT_TRUE(poll_for(checkpoint, pid)) << "the run ended before writing a checkpoint; make kSteps larger";
  // A little past the first checkpoint, so rows after it sit in the partial file too.
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ASSERT_EQ(::kill(pid, sig), 0);
  int signal_no = 0;
  const int code = wait_exit(pid, &signal_no);
  if (sig == SIGKILL) {
    EXPECT_EQ(signal_no, SIGKILL);
  } else {
    EXPECT_EQ(code, 130) << slurp(out.string() + ".stderr");
    EXPECT_NE(slurp(out.string() + ".stderr").find("checkpoint written"), std::string::npos);
  }
  // Nothing half-written: only the partial series and the checkpoint (a kill -9 during a checkpoint
  // write may also leave that write's temporary file, which --resume never reads).
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string n = e.path().filename().string();
    files.push_back(n);
    const bool allowed = n == ".series.csv.partial" || n == "checkpoint.state" ||
                         (sig == SIGKILL && n.rfind("checkpoint.state.tmp.", 0) == 0);
    EXPECT_TRUE(allowed) << "unexpected file after the interruption: " << n;
  }
  EXPECT_TRUE(fs::exists(out / ".series.csv.partial"));
  EXPECT_TRUE(fs::exists(checkpoint));
  EXPECT_FALSE(fs::exists(out / "series.csv"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  // Interrupted mid-run, not at the end: the partial file has fewer rows than the finished series.
  const std::string partial = slurp(out / ".series.csv.partial"), full = slurp(ref / "series.csv");
  EXPECT_LT(partial.size(), full.size()) << "the interruption came after the run had finished its rows";

  const int resumed = wait_exit(start(f.scene, out, true));
  ASSERT_EQ(resumed, 0) << slurp(out.string() + ".stderr");
  const std::string series = slurp(out / "series.csv");
  EXPECT_EQ(series, full) << name << ": resumed series.csv differs from the uninterrupted run";
  EXPECT_EQ(std::count(series.begin(), series.end(), '\n'), 2 + kSteps / 1000);
  EXPECT_EQ(slurp(out / "summary.json"), slurp(ref / "summary.json")) << name << ": resumed summary.json differs";
  EXPECT_EQ(slurp(out / "summary.json").find("wall_time"), std::string::npos) << "timings belong in timing.json";
  EXPECT_NE(slurp(out / "timing.json").find("\"resumed\": true"), std::string::npos);
  EXPECT_FALSE(fs::exists(checkpoint)) << "a finished run removes its checkpoint";
  EXPECT_FALSE(fs::exists(out / ".series.csv.partial"));
  std::printf("%s: interrupted with %zu of %zu series bytes written, then resumed and compared\n", name.c_str(),
              partial.size(), full.size());
}

TEST(CliRestart, KillMinus9ThenResumeIsByteIdentical) { interrupt_and_resume(SIGKILL, "kill9"); }

TEST(CliRestart, SigintExits130WithCheckpointThenResumeIsByteIdentical) { interrupt_and_resume(SIGINT, "sigint"); }

}  // namespace
