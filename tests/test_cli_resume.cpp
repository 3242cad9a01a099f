// Exact resume and restart of a periodic biaxial run through the real `clump2d run` (label cli):
//   - interrupted at 12 moments (kill -9 inside each stage, on a checkpoint step and the step
//     after it, on a stage's last step, SIGTERM and SIGINT, during a checkpoint's write and
//     between the write and its rename, twice in one run), then --resume: series.csv,
//     summary.json, every stage-end state and VTK snapshot byte-identical to the uninterrupted run;
//   - --resume refuses (exit 2, nothing changed) a missing checkpoint, a missing partial series and
//     a partial series that does not match the checkpoint (it used to drop rows silently);
//   - --from a stage-end state with the scene unchanged but for start_stage continues bit for bit:
//     the shear rows and the results equal the uninterrupted run's (the campaign's prep -> test
//     split relies on it; the curves used to drift by up to 1.6 % in eps_v).
// The interruptions are made deterministic by the runner's test hook CLUMP2D_TEST_INTERRUPT
// ("<kill|term|int|checkpoint|rename>@<step>", runner.cpp). The scene: 36 trimers of the stability
// suite (cases/tests/stability/sigma0_4MPa.toml) with friction in shear, a dt recomputed every
// 1000 steps, checkpoints every 1500 steps, sheared to 3 %.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_spawn_util.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kBinary = fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d";
// One directory per test: ctest runs each test of this file as its own process, side by side.
fs::path root() {
  static const fs::path r = fs::path(CLUMP2D_BINARY_DIR) / "test_cli_resume" /
                            ::testing::UnitTest::GetInstance()->current_test_info()->name();
  return r;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "scene template has no '" << from << "'";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The test scene, from the stability case; start_stage for the --from run.
std::string scene_text(const std::string& start_stage = "") {
  std::string t = slurp(fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "tests" / "stability" / "sigma0_4MPa.toml");
  t = replace(t, "name = \"stability-sigma0_4MPa\"", "name = \"resume\"\ncheckpoint_interval = 1500\nvtk_interval = 700");
  t = replace(t, "output_interval = 200", "output_interval = 250");
  t = replace(t, "snapshots = false", "snapshots = true");
  t = replace(t, "consolidate_mu = 0.0", "consolidate_mu = 0.5");
  t = replace(t, "shear_strain = 0.1", "shear_strain = 0.03");
  t = replace(t, "safety = 0.25", "safety = 0.25\ninterval = 1000");
  if (!start_stage.empty()) t = replace(t, "boundary = \"periodic\"", "boundary = \"periodic\"\nstart_stage = \"" + start_stage + "\"");
  return t;
}

using cli_spawn::Exit;

Exit run(const fs::path& scene, const fs::path& out, const std::vector<std::string>& extra, const std::string& interrupt = "") {
  std::vector<std::string> a = {kBinary.string(), "run", scene.string(), "--out", out.string(), "--quiet"};
  a.insert(a.end(), extra.begin(), extra.end());
  const pid_t pid = cli_spawn::spawn(std::move(a), out.string() + ".stderr", true, [&interrupt] {
    if (!interrupt.empty()) ::setenv("CLUMP2D_TEST_INTERRUPT", interrupt.c_str(), 1);
    else ::unsetenv("CLUMP2D_TEST_INTERRUPT");
  });
  return cli_spawn::wait_exit(pid);
}

// The reference: the whole run uninterrupted, and its stage boundaries.
struct Reference {
  fs::path scene, out;
  std::vector<long long> stage_end;  // end_step of compact, equilibrate, consolidate, shear
  std::vector<std::string> files;    // the files compared byte for byte
};

const Reference& reference() {
  static Reference ref = [] {
    Reference r;
    fs::remove_all(root());
    fs::create_directories(root());
    r.scene = root() / "scene.toml";
    std::ofstream(r.scene) << scene_text();
    r.out = root() / "reference";
    const Exit e = run(r.scene, r.out, {});
    EXPECT_EQ(e.code, 0) << slurp(r.out.string() + ".stderr");
    const auto j = nlohmann::json::parse(slurp(r.out / "summary.json"));
    for (const auto& st : j["stages"]) r.stage_end.push_back(st["end_step"].get<long long>());
    r.files = {"series.csv", "summary.json", "series.columns.json"};
    for (const auto& entry : fs::directory_iterator(r.out)) {
      const std::string n = entry.path().filename().string();
      if (n.rfind("state_", 0) == 0 || n.rfind("snapshot_", 0) == 0 || n.rfind("vtk_", 0) == 0) r.files.push_back(n);
    }
    // The VTK time series (every 700 steps): its frames too, byte for byte.
    for (const auto& entry : fs::directory_iterator(r.out / "vtk")) r.files.push_back("vtk/" + entry.path().filename().string());
    EXPECT_GT(r.files.size(), 40u) << "the reference run wrote no VTK series";
    return r;
  }();
  return ref;
}

void expect_identical(const fs::path& out, const std::string& what) {
  const Reference& ref = reference();
  for (const std::string& f : ref.files)
    EXPECT_TRUE(fs::exists(out / f) && slurp(out / f) == slurp(ref.out / f)) << what << ": " << f << " differs";
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string n = entry.path().filename().string();
    EXPECT_EQ(n.find(".tmp."), std::string::npos) << what << ": temporary file left: " << n;
    EXPECT_NE(n, ".series.csv.partial") << what;
    EXPECT_NE(n, "checkpoint.state") << what;
  }
  // No frame the uninterrupted run did not write (a frame of the killed process after the
  // checkpoint is written again by the resumed one, and the collections list each frame once).
  for (const auto& entry : fs::directory_iterator(out / "vtk")) {
    const std::string n = "vtk/" + entry.path().filename().string();
    EXPECT_NE(std::find(ref.files.begin(), ref.files.end(), n), ref.files.end()) << what << ": extra frame " << n;
  }
}

// One interrupted run, resumed until it finishes; `moments` are the interruptions in order.
void interrupt_and_resume(const std::string& name, const std::vector<std::string>& moments) {
  const Reference& ref = reference();
  ASSERT_EQ(ref.stage_end.size(), 4u);
  const fs::path out = root() / name;
  fs::remove_all(out);
  bool first = true;
  for (const std::string& m : moments) {
    const Exit e = run(ref.scene, out, first ? std::vector<std::string>{} : std::vector<std::string>{"--resume"}, m);
    first = false;
    const std::string kind = m.substr(0, m.find('@'));
    if (kind == "term") EXPECT_EQ(e.code, 143) << name << " " << m;
    else if (kind == "int") EXPECT_EQ(e.code, 130) << name << " " << m;
    else EXPECT_EQ(e.signal, SIGKILL) << name << " " << m << " (exit " << e.code << ")";
    EXPECT_FALSE(fs::exists(out / "summary.json")) << name << " " << m << ": a summary after an interruption";
    EXPECT_FALSE(fs::exists(out / "series.csv")) << name << " " << m;
  }
  const Exit done = run(ref.scene, out, {"--resume"});
  ASSERT_EQ(done.code, 0) << name << ": " << slurp(out.string() + ".stderr");
  expect_identical(out, name);
  // The cost is the whole run's: every process up to the checkpoint the next one continued.
  const auto timing = nlohmann::json::parse(slurp(out / "timing.json"));
  EXPECT_TRUE(timing["resumed"].get<bool>()) << name;
  EXPECT_EQ(timing["processes"].get<long long>(), static_cast<long long>(moments.size()) + 1) << name;
  EXPECT_GT(timing["cpu_time_s"].get<double>(), timing["cpu_time_s_this_process"].get<double>()) << name;
  EXPECT_GT(timing["wall_time_s"].get<double>(), timing["wall_time_s_this_process"].get<double>()) << name;
}

std::string at(const char* what, long long step) { return std::string(what) + "@" + std::to_string(step); }

// The checkpoint step (1500 k) nearest below s.
long long checkpoint_below(long long s) { return (s / 1500) * 1500; }

TEST(CliResume, TwelveInterruptionsEachResumeByteIdentical) {
  const Reference& ref = reference();
  ASSERT_EQ(ref.stage_end.size(), 4u);
  const long long compact = ref.stage_end[0], equilibrate = ref.stage_end[1], consolidate = ref.stage_end[2],
                  shear = ref.stage_end[3];
  std::printf("reference: stages end at %lld, %lld, %lld, %lld\n", compact, equilibrate, consolidate, shear);
  ASSERT_GT(equilibrate - compact, 1500) << "the scene must checkpoint inside equilibration";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"kill_compaction", {at("kill", compact / 2 + 7)}},
      {"kill_on_checkpoint", {at("kill", checkpoint_below(compact - 1))}},
      {"kill_after_checkpoint", {at("kill", checkpoint_below(compact - 1) + 1)}},
      {"kill_stage_end", {at("kill", compact)}},  // right after the step that ends compaction and its snapshot
      {"kill_equilibrate", {at("kill", (compact + equilibrate) / 2)}},
      {"term_consolidate", {at("term", (equilibrate + consolidate) / 2 + 3)}},
      {"int_shear", {at("int", (consolidate + shear) / 2 + 11)}},
      {"during_checkpoint_write", {at("checkpoint", checkpoint_below((equilibrate + consolidate) / 2))}},
      {"before_checkpoint_rename", {at("rename", checkpoint_below((consolidate + shear) / 2))}},
      {"term_stage_end", {at("term", consolidate)}},
      {"kill_last_steps", {at("kill", shear - 2)}},
      {"twice", {at("kill", compact + 100), at("kill", (consolidate + shear) / 2)}},
  };
  for (const auto& [name, moments] : cases) interrupt_and_resume(name, moments);
}

TEST(CliResume, RefusesWhatItCannotContinueExactly) {
  const Reference& ref = reference();
  const fs::path out = root() / "refusals";
  fs::remove_all(out);
  // No checkpoint at all.
  Exit e = run(ref.scene, out, {"--resume"});
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(slurp(out.string() + ".stderr").find("no checkpoint"), std::string::npos);
  // A checkpoint without its partial series.
  fs::remove_all(out);
  ASSERT_EQ(run(ref.scene, out, {}, at("kill", ref.stage_end[1] + 3)).signal, SIGKILL);
  const std::string partial = slurp(out / ".series.csv.partial");
  fs::remove(out / ".series.csv.partial");
  e = run(ref.scene, out, {"--resume"});
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(slurp(out.string() + ".stderr").find("partial series of the interrupted run is missing"), std::string::npos);
  // A partial series with a row missing before the checkpoint.
  std::istringstream in(partial);
  std::string line, cut;
  int n = 0;
  while (std::getline(in, line))
    if (n++ != 5) cut += line + "\n";
  std::ofstream(out / ".series.csv.partial") << cut;
  e = run(ref.scene, out, {"--resume"});
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(slurp(out.string() + ".stderr").find("does not match the checkpoint"), std::string::npos);
  // Nothing was written by the refusals: the checkpoint is still there for a correct resume.
  std::ofstream(out / ".series.csv.partial") << partial;
  EXPECT_EQ(run(ref.scene, out, {"--resume"}).code, 0);
  expect_identical(out, "after refusals");
}

// --from the end of equilibration, the scene unchanged but for start_stage = "consolidate".
TEST(CliResume, FromAStageEndContinuesBitForBit) {
  const Reference& ref = reference();
  const fs::path scene = root() / "from_scene.toml";
  std::ofstream(scene) << scene_text("consolidate");
  const fs::path out = root() / "from";
  fs::remove_all(out);
  const Exit e = run(scene, out, {"--from", (ref.out / "state_1_equilibrate.state").string()});
  ASSERT_EQ(e.code, 0) << slurp(out.string() + ".stderr");
  // The shear rows: every column but the energy ledger's (it starts again with the new run).
  auto rows = [](const fs::path& f) {
    std::vector<std::vector<std::string>> shear;
    std::istringstream in(slurp(f));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<std::string> fields;
      std::istringstream ls(line);
      for (std::string x; std::getline(ls, x, ',');) fields.push_back(x);
      if (fields.size() > 2 && fields[2] == "shear") shear.push_back(fields);
    }
    return shear;
  };
  const auto a = rows(ref.out / "series.csv"), b = rows(out / "series.csv");
  ASSERT_GT(a.size(), 10u);
  ASSERT_EQ(a.size(), b.size());
  // Columns 20-26 are boundary_work .. energy_error (series.columns.json).
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t c = 0; c < a[i].size(); ++c) {
      if (c >= 20 && c <= 26) continue;
      ASSERT_EQ(a[i][c], b[i][c]) << "shear row " << i << " column " << c;
    }
  const auto ja = nlohmann::json::parse(slurp(ref.out / "summary.json"));
  const auto jb = nlohmann::json::parse(slurp(out / "summary.json"));
  for (const char* k : {"sin_phi_max", "eps_a_at_peak", "phi_residual_deg", "eps_v_final", "steps", "solid_fraction_at_shear_start"})
    EXPECT_EQ(ja[k], jb[k]) << k;
  for (const char* d : {"elements", "grains", "contacts", "boundary"})
    EXPECT_EQ(slurp(ref.out / ("snapshot_3_shear_" + std::string(d) + ".vtp")),
              slurp(out / ("snapshot_3_shear_" + std::string(d) + ".vtp")))
        << d;
}

}  // namespace
