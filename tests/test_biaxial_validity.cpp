// A failed stage never reads as a result (label biaxial). Each scene below has a stage that cannot
// end on its criterion; the run must stop there, exit 4, print one loud line and write
// summary.json with "valid": false and the reason, and the scenes that do reach every criterion
// stay valid (exit 0):
//   - the issue's example: a wall box at 200 kPa with compact_p = 4e4 (default.toml's ratio);
//     compaction used to end at step 6 on the walls' force per length with no grain contact, the
//     consolidation hit its cap at p = 6 kPa, the shear ran anyway and the run exited 0 with
//     phi_max printed;
//   - consolidation capped (consolidate_steps too small for the servo to reach sigma0);
//   - compaction that reaches compact_p on wall contacts alone (a degenerate packing);
//   - equilibration that unjams (coordination below 1), unless allow_unjammed_equilibrium says so;
//   - the scene's step cap reached before the protocol finished.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/input_error.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

namespace {

namespace fs = std::filesystem;
using namespace clump2d;

const fs::path kSource = CLUMP2D_SOURCE_DIR;
const fs::path kBinary = fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d";
const fs::path kRoot = fs::path(CLUMP2D_BINARY_DIR) / "test_biaxial_validity";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

std::string edit(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "no '" << from << "' in the scene";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

struct Outcome {
  int exit_code = -1;
  std::string message;
  nlohmann::json summary;
};

Outcome run_text(const std::string& name, const std::string& text) {
  const fs::path out = kRoot / name;
  fs::remove_all(out);
  fs::create_directories(kRoot);
  const fs::path scene = kRoot / (name + ".toml");
  std::ofstream(scene) << text;
  LoadedScene ls = read_scene_file(scene);
  RunOptions opt;
  opt.out_dir = out;
  opt.quiet = true;
  const RunResult r = run_scene(ls, opt);
  Outcome o{r.exit_code, r.message, {}};
  if (fs::exists(out / "summary.json")) o.summary = nlohmann::json::parse(slurp(out / "summary.json"));
  return o;
}

// The opt-in line of the example scenes (cases/biaxial/walls.toml, default.toml), removed where a
// test needs the scene without it.
const char* kSceneOptIn =
    "allow_unjammed_equilibrium = true   # the fast frictionless compaction unjams at zero strain rate; stage 3 closes it\n";

// The issue's scene: cases/biaxial/walls.toml at sigma0 = 200 kPa, compact_p = 40 kPa, without
// the scene's allow_unjammed_equilibrium (the tests below add it where they mean it).
std::string walls_200kPa() {
  std::string t = slurp(kSource / "cases" / "biaxial" / "walls.toml");
  t = edit(t, kSceneOptIn, "");
  t = edit(t, "compact_p = 2e5", "compact_p = 4e4");
  t = edit(t, "sigma0 = 1e6", "sigma0 = 2e5");
  return edit(t, "shear_strain = 0.2", "shear_strain = 0.01");
}

void expect_invalid(const Outcome& o, const std::string& reason_fragment) {
  EXPECT_EQ(o.exit_code, 4) << o.message;
  ASSERT_TRUE(o.summary.is_object()) << "summary.json missing: " << o.message;
  EXPECT_FALSE(o.summary["valid"].get<bool>());
  const std::string reasons = o.summary["invalid_reasons"].dump();
  EXPECT_NE(reasons.find(reason_fragment), std::string::npos) << reasons;
  EXPECT_NE(o.message.find("INVALID RESULT"), std::string::npos) << o.message;
}

TEST(BiaxialValidity, TheIssuesWallBoxAt200kPaIsNotAResult) {
  // As written (equilibration unjams: degenerate without the opt-in).
  expect_invalid(run_text("walls_200kPa", walls_200kPa()), "stage equilibrate ended unjammed");
  // With the opt-in and the consolidation too short to reach sigma0: the cap, and no shear.
  std::string t = edit(walls_200kPa(), "compact_mu = 0.0", "compact_mu = 0.0\nallow_unjammed_equilibrium = true\nconsolidate_steps = 3000");
  const Outcome o = run_text("walls_200kPa_cap", t);
  expect_invalid(o, "stage consolidate hit its step cap (consolidate_steps = 3000)");
  ASSERT_TRUE(o.summary.is_object());
  EXPECT_EQ(o.summary["final_stage"], "consolidate") << "a failed stage stops the run";
  EXPECT_FALSE(o.summary["stages"][2]["criterion_met"].get<bool>());
  // The compaction's criterion is the mean Love stress: it no longer ends within a few steps on
  // the walls' force per length.
  EXPECT_GT(o.summary["stages"][0]["end_step"].get<long long>(), 1000);
  EXPECT_TRUE(o.summary["stages"][0]["criterion_met"].get<bool>());
}

TEST(BiaxialValidity, OptInAcceptsTheUnjammedEquilibriumAndTheRunIsValid) {
  const std::string t = edit(walls_200kPa(), "compact_mu = 0.0", "compact_mu = 0.0\nallow_unjammed_equilibrium = true");
  const Outcome o = run_text("walls_200kPa_optin", t);
  EXPECT_EQ(o.exit_code, 0) << o.message;
  ASSERT_TRUE(o.summary.is_object());
  EXPECT_TRUE(o.summary["valid"].get<bool>());
  EXPECT_TRUE(o.summary["invalid_reasons"].empty());
  EXPECT_TRUE(o.summary.contains("phi_max_deg"));
}

// cases/biaxial/default.toml (the main job's scene) at 400 grains, stopped after stage 2, without
// its allow_unjammed_equilibrium: the fast compaction leaves a gas in which two grain pairs touch
// at the stage's end (coordination 0.01, p 0.6 kPa after 200 kPa), and its unbalanced ratio is
// below 0.01 because the free grains carry no force: not an equilibrium.
std::string default_400_grains_to_stage_2() {
  std::string t = slurp(kSource / "cases" / "biaxial" / "default.toml");
  t = edit(t, "count = 160", "count = 400");
  t = edit(t, kSceneOptIn, "");
  return edit(t, "equilibrate_unbalanced = 0.01", "equilibrate_unbalanced = 0.01\nend_stage = \"equilibrate\"");
}

TEST(BiaxialValidity, AGasOfCollidingGrainsIsNoEquilibrium) {
  const Outcome gas = run_text("default_400_gas", default_400_grains_to_stage_2());
  expect_invalid(gas, "stage equilibrate ended unjammed (coordination ");
  ASSERT_TRUE(gas.summary.is_object());
  EXPECT_FALSE(gas.summary["stages"][1]["criterion_met"].get<bool>());
  EXPECT_EQ(gas.summary["stages"][1]["end_reason"], "unjammed at zero strain rate (coordination below 1)");

  // With the opt-in the same end is accepted, under its own name.
  const std::string t = edit(default_400_grains_to_stage_2(), "end_stage", "allow_unjammed_equilibrium = true\nend_stage");
  const Outcome optin = run_text("default_400_gas_optin", t);
  EXPECT_EQ(optin.exit_code, 0) << optin.message;
  ASSERT_TRUE(optin.summary.is_object());
  EXPECT_TRUE(optin.summary["valid"].get<bool>());
  EXPECT_EQ(optin.summary["stages"][1]["end_reason"], "unjammed at zero strain rate (coordination below 1)");
}

TEST(BiaxialValidity, ALoadBearingNetworkStillEndsOnTheUnbalancedRatio) {
  // The LIGGGHTS cross-check's wall-box preparation (60 grains) relaxes to a packing that holds:
  // coordination about 2.5 at the end of stage 2 (validation/liggghts/cases/wallbox_prep.toml).
  const Outcome o = run_text("wallbox_prep", slurp(kSource / "validation" / "liggghts" / "cases" / "wallbox_prep.toml"));
  EXPECT_EQ(o.exit_code, 0) << o.message;
  ASSERT_TRUE(o.summary.is_object());
  EXPECT_EQ(o.summary["stages"][1]["end_reason"], "unbalanced ratio below tolerance");
  EXPECT_TRUE(o.summary["stages"][1]["criterion_met"].get<bool>());
}

TEST(BiaxialValidity, CompactionOnWallContactsAloneIsDegenerate) {
  // Two discs, each squeezed between the left and right walls (0.5 mm of overlap per side), far
  // apart vertically: the Love stress is wall contacts only.
  const std::string t = R"([scene]
name = "wall-only"
density = 2000.0
steps = 100000
output_interval = 10
[[wall]]
name = "left"
point = [0.0, 0.0]
normal = [1.0, 0.0]
[[wall]]
name = "right"
point = [0.019, 0.0]
normal = [-1.0, 0.0]
[[wall]]
name = "bottom"
point = [0.0, 0.0]
normal = [0.0, 1.0]
[[wall]]
name = "top"
point = [0.0, 0.2]
normal = [0.0, -1.0]
[[grain]]
elements = [[0.0095, 0.05, 0.01]]
[[grain]]
elements = [[0.0095, 0.15, 0.01]]
[[engine]]
type = "verlet_collider"
[[engine]]
type = "linear_spring"
kn = 1e8
ks = 1e8
mu = 0.5
[[engine]]
type = "biaxial_protocol"
boundary = "walls"
compact_p = 1e3
sigma0 = 1e4
[[engine]]
type = "leapfrog"
[[engine]]
type = "critical_timestep"
)";
  const Outcome o = run_text("wall_only", t);
  expect_invalid(o, "stage compact ended with no grain-grain contact");
}

TEST(BiaxialValidity, AStepCapInsideTheProtocolIsNotAResult) {
  std::string t = edit(walls_200kPa(), "steps = 3000000", "steps = 5000");
  t = edit(t, "compact_mu = 0.0", "compact_mu = 0.0\nallow_unjammed_equilibrium = true");
  expect_invalid(run_text("step_cap", t), "the protocol did not finish: stage compact");
}

// The user-facing side: `clump2d run` prints one loud line on stderr and exits 4.
TEST(BiaxialValidity, TheCliSaysSoLoudly) {
  ASSERT_TRUE(fs::exists(kBinary));
  const fs::path scene = kRoot / "cli.toml";
  fs::create_directories(kRoot);
  std::ofstream(scene) << edit(walls_200kPa(), "compact_mu = 0.0", "compact_mu = 0.0\nallow_unjammed_equilibrium = true\nconsolidate_steps = 3000");
  const fs::path out = kRoot / "cli", err = kRoot / "cli.stderr";
  const std::string cmd = "'" + kBinary.string() + "' run '" + scene.string() + "' --out '" + out.string() + "' --quiet 2>'" +
                          err.string() + "' >/dev/null";
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 4);
  const std::string e = slurp(err);
  EXPECT_NE(e.find("clump2d: INVALID RESULT"), std::string::npos) << e;
  EXPECT_NE(e.find("consolidate_steps"), std::string::npos) << e;
}

// The tools downstream: compare refuses an invalid run unless --allow-invalid (then marks it),
// plot marks it with a watermark and a warning. The invalid run here stopped inside the shear (the
// scene's step cap), so it has shear rows that look like a curve.
TEST(BiaxialValidity, CompareRefusesAndPlotMarksAnInvalidRun) {
  ASSERT_TRUE(fs::exists(kBinary));
  std::string valid = edit(walls_200kPa(), "compact_mu = 0.0", "compact_mu = 0.0\nallow_unjammed_equilibrium = true");
  const Outcome a = run_text("tools_valid", valid);
  ASSERT_EQ(a.exit_code, 0) << a.message;
  const long long shear_start = a.summary["stages"][3]["start_step"].get<long long>();
  const long long steps = a.summary["steps"].get<long long>();
  const Outcome b = run_text("tools_invalid", edit(valid, "steps = 3000000", "steps = " + std::to_string((shear_start + steps) / 2)));
  expect_invalid(b, "the protocol did not finish: stage shear");
  auto sh = [](const std::string& cmd, std::string* out) {
    const fs::path log = kRoot / "tools.log";
    const int status = std::system((cmd + " >'" + log.string() + "' 2>&1").c_str());
    *out = slurp(log);
    return WEXITSTATUS(status);
  };
  const std::string dirs = "'" + (kRoot / "tools_valid").string() + "' '" + (kRoot / "tools_invalid").string() + "'";
  std::string text;
  EXPECT_EQ(sh("'" + kBinary.string() + "' compare " + dirs + " --no-plot --out '" + (kRoot / "cmp").string() + "'", &text), 2);
  EXPECT_NE(text.find("not valid"), std::string::npos) << text;
  EXPECT_EQ(sh("'" + kBinary.string() + "' compare " + dirs + " --no-plot --allow-invalid --out '" + (kRoot / "cmp").string() + "'",
               &text), 0)
      << text;
  EXPECT_NE(text.find("[INVALID]"), std::string::npos) << text;
  EXPECT_EQ(sh("'" + kBinary.string() + "' plot '" + (kRoot / "tools_invalid").string() + "' --out '" + (kRoot / "plot").string() + "'",
               &text), 0)
      << text;
  EXPECT_NE(text.find("WARNING"), std::string::npos) << text;
}

}  // namespace

// end_stage: a preparation run stops when its last stage ends on its criterion, valid, with that
// stage's snapshot as its result and no shear results; an end before the start is refused.
TEST(BiaxialValidity, EndStageStopsAValidPreparationAfterItsStage) {
  std::string t = slurp(kSource / "cases" / "tests" / "stability" / "sigma0_4MPa.toml");
  t = edit(t, "snapshots = false", "snapshots = true");
  t = edit(t, "boundary = \"periodic\"", "boundary = \"periodic\"\nend_stage = \"equilibrate\"");
  const Outcome o = run_text("end_stage_equilibrate", t);
  EXPECT_EQ(o.exit_code, 0) << o.message;
  ASSERT_TRUE(o.summary.is_object()) << o.message;
  EXPECT_TRUE(o.summary["valid"].get<bool>()) << o.summary["invalid_reasons"].dump();
  EXPECT_EQ(o.summary["final_stage"], "equilibrate");
  EXPECT_EQ(o.summary["stop_reason"], "biaxial_protocol: end_stage equilibrate reached");
  ASSERT_EQ(o.summary["stages"].size(), 2u);
  EXPECT_TRUE(o.summary["stages"][1]["criterion_met"].get<bool>());
  EXPECT_FALSE(o.summary.contains("phi_max_deg")) << "no shear, no shear results";
  EXPECT_TRUE(fs::exists(kRoot / "end_stage_equilibrate" / "state_1_equilibrate.state"));
  EXPECT_FALSE(fs::exists(kRoot / "end_stage_equilibrate" / "state_2_consolidate.state"));

  const std::string back = edit(edit(t, "end_stage = \"equilibrate\"", "end_stage = \"compact\""), "boundary = \"periodic\"",
                                "boundary = \"periodic\"\nstart_stage = \"consolidate\"");
  const fs::path scene = kRoot / "end_before_start.toml";
  std::ofstream(scene) << back;
  LoadedScene ls = read_scene_file(scene);
  RunOptions opt;
  opt.out_dir = kRoot / "end_before_start";
  opt.quiet = true;
  try {
    const RunResult r = run_scene(ls, opt);
    EXPECT_EQ(r.exit_code, 2) << r.message;
    EXPECT_NE(r.message.find("end_stage"), std::string::npos) << r.message;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("comes before start_stage"), std::string::npos) << e.what();
  }
}
