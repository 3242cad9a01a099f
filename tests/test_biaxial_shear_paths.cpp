// The shear paths of biaxial_protocol other than the monotonic one (label biaxial): constant
// volume (shear_path = "constant_volume") holds the cell's or box's area to round-off while the
// axial strain runs and reports the stress path; cyclic runs strain-controlled axial cycles at
// constant lateral stress. Each starts --from the consolidated state of a 40-grain prep (the
// reference set's scenes, end_stage = "consolidate"), a second or less each. Their validity
// criteria are tested by making them fail; their keys are refused where they do not apply; a run
// killed inside each path's shear resumes to the uninterrupted run's series and summary, byte for
// byte (their state is saved and read back whole).
#include <gtest/gtest.h>

#include <cstdlib>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/csv.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

namespace {

namespace fs = std::filesystem;
using namespace clump2d;

const fs::path kSource = CLUMP2D_SOURCE_DIR;
const fs::path kRoot = fs::path(CLUMP2D_BINARY_DIR) / "test_biaxial_shear_paths";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

// The reference scene `name` with its biaxial_protocol keys changed: every `key = value` line whose
// key is in `set` is replaced, the others of `set` are added after `type = "biaxial_protocol"`.
std::string edited(const std::string& name, const std::vector<std::pair<std::string, std::string>>& set) {
  std::istringstream in(slurp(kSource / "tests/reference/scenes" / (name + ".toml")));
  std::ostringstream out;
  std::string line;
  while (std::getline(in, line)) {
    bool replaced = false;
    for (const auto& [k, v] : set)
      if (line.rfind(k + " =", 0) == 0 || line.rfind(k + "=", 0) == 0) replaced = true;
    if (replaced) continue;
    out << line << "\n";
    if (line == "type = \"biaxial_protocol\"")
      for (const auto& [k, v] : set) out << k << " = " << v << "\n";
  }
  return out.str();
}

struct Outcome {
  int exit_code = -1;
  std::string message;
  nlohmann::json summary;
  fs::path dir;
};

Outcome run_text(const std::string& name, const std::string& text, const fs::path& from = {}) {
  const fs::path out = kRoot / name;
  fs::remove_all(out);
  fs::create_directories(kRoot);
  const fs::path file = kRoot / (name + ".toml");
  std::ofstream(file) << text;
  Outcome o;
  o.dir = out;
  try {
    LoadedScene ls = read_scene_file(file);
    RunOptions opt;
    opt.out_dir = out;
    opt.quiet = true;
    if (!from.empty()) opt.from_state = from;
    const RunResult r = run_scene(ls, opt);
    o.exit_code = r.exit_code;
    o.message = r.message;
  } catch (const std::exception& e) {
    o.exit_code = 2;
    o.message = e.what();
  }
  if (fs::exists(out / "summary.json")) o.summary = nlohmann::json::parse(slurp(out / "summary.json"));
  return o;
}

// The consolidated state of the reference scene (periodic or walls), made once per test binary.
fs::path consolidated(const std::string& scene) {
  const fs::path state = kRoot / ("prep_" + scene) / "state_2_consolidate.state";
  if (fs::exists(state)) return state;
  const Outcome o = run_text("prep_" + scene, edited(scene, {{"end_stage", "\"consolidate\""}}));
  EXPECT_EQ(o.exit_code, 0) << o.message;
  return state;
}

// A shear-only run of `scene` --from its consolidated state.
using Keys = std::vector<std::pair<std::string, std::string>>;

Outcome shear(const std::string& name, const std::string& scene, Keys keys) {
  keys.push_back({"start_stage", "\"shear\""});
  return run_text(name, edited(scene, keys), consolidated(scene));
}

bool has_reason(const Outcome& o, const std::string& fragment) {
  for (const auto& r : o.summary.value("invalid_reasons", nlohmann::json::array()))
    if (r.get<std::string>().find(fragment) != std::string::npos) return true;
  return false;
}

// The shear rows' column `name` of series.csv.
std::vector<double> shear_column(const Outcome& o, const std::string& name) {
  std::ifstream in(o.dir / "series.csv");
  std::string header, line;
  std::getline(in, header);
  const std::vector<std::string> cols = split_csv_line(header);
  std::size_t c = 0, stage = 0;
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (cols[i] == name) c = i;
    if (cols[i] == "stage") stage = i;
  }
  std::vector<double> v;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split_csv_line(line);
    if (f.size() > c && f[stage] == "shear") v.push_back(std::stod(f[c]));
  }
  return v;
}

void expect_constant_area(const std::string& scene) {
  const Outcome o = shear("cv_" + scene, scene, {{"shear_path", "\"constant_volume\""}, {"shear_strain", "0.01"}});
  ASSERT_TRUE(o.exit_code == 0 || o.exit_code == 4) << o.message;
  EXPECT_FALSE(has_reason(o, "did not hold the area")) << o.summary.dump();
  const nlohmann::json& c = o.summary.at("constant_volume");
  EXPECT_LT(c["area_max_rel_deviation"].get<double>(), 1e-12);
  EXPECT_DOUBLE_EQ(c["delta_p_Pa"].get<double>(), c["p_end_Pa"].get<double>() - c["p_start_Pa"].get<double>());
  EXPECT_NEAR(c["p_start_Pa"].get<double>(), 1e6, 0.1e6);  // from the consolidated state
  EXPECT_GT(o.summary["eps_a_final"].get<double>(), 0.0099);
  const std::vector<double> eps_v = shear_column(o, "eps_v"), eps_xx = shear_column(o, "eps_xx");
  ASSERT_GT(eps_v.size(), 5u);
  for (double e : eps_v) EXPECT_LT(std::fabs(e), 1e-9);
  // The lateral strain follows the axial one: extension, eps_xx = -eps_a at constant area.
  EXPECT_NEAR(eps_xx.back(), -o.summary["eps_a_final"].get<double>(), 1e-6);
  // The lateral stress is not held (there is no servo): it is not reported as the servo's error.
  EXPECT_FALSE(o.summary.contains("servo_mean_rel_error_shear"));
}

TEST(BiaxialShearPaths, ConstantVolumeHoldsTheCellArea) { expect_constant_area("biaxial_periodic"); }

TEST(BiaxialShearPaths, ConstantVolumeHoldsTheWallBoxArea) { expect_constant_area("biaxial_walls"); }

TEST(BiaxialShearPaths, AnAreaBeyondTheToleranceIsInvalid) {
  // The round-off of the driving (~1e-16) is above a tolerance of 1e-20: the criterion must say so.
  const Outcome o = shear("cv_tight", "biaxial_periodic",
                          {{"shear_path", "\"constant_volume\""}, {"shear_strain", "0.002"},
                           {"constant_volume_tolerance", "1e-20"}});
  EXPECT_EQ(o.exit_code, 4) << o.message;
  EXPECT_TRUE(has_reason(o, "did not hold the area")) << o.summary.dump();
}

TEST(BiaxialShearPaths, ConstantVolumeRefusesTheCircularSpecimen) {
  std::string text = edited("biaxial_circular", {{"shear_path", "\"constant_volume\""}});
  const Outcome o = run_text("cv_circular", text);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.message.find("biaxial_protocol.shear_path"), std::string::npos) << o.message;
  EXPECT_FALSE(fs::exists(o.dir / "summary.json"));
}

TEST(BiaxialShearPaths, CyclicRunsItsCyclesAtConstantLateralStress) {
  const double amplitude = 0.004;
  const Outcome o = shear("cyclic", "biaxial_periodic",
                          {{"shear_path", "\"cyclic\""}, {"cyclic_amplitude", "0.004"}, {"cyclic_cycles", "2"}});
  ASSERT_EQ(o.exit_code, 0) << o.message;
  const nlohmann::json& rev = o.summary.at("cyclic").at("reversals");
  ASSERT_EQ(rev.size(), 5u) << o.summary.dump();  // +a, -a, +a, -a, and the end at 0
  for (std::size_t i = 0; i < 4; ++i) {
    const double e = rev[i]["eps_a"].get<double>();
    EXPECT_NEAR(e, i % 2 == 0 ? amplitude : -amplitude, 1e-5) << i;
    // Compression peaks carry a larger deviator than the extension that follows them.
    if (i % 2 == 0) {
      EXPECT_GT(rev[i]["q_Pa"].get<double>(), rev[i + 1]["q_Pa"].get<double>());
    }
  }
  EXPECT_NEAR(rev[4]["eps_a"].get<double>(), 0.0, 1e-5);
  EXPECT_EQ(o.summary["stages"][0]["end_reason"], "cyclic_cycles done");
  // The axial strain stays within the amplitude (one step's overshoot), both ways; the rows, every
  // output_interval steps, come near it.
  const std::vector<double> eps_a = shear_column(o, "eps_a");
  double lo = 0.0, hi = 0.0;
  for (double e : eps_a) lo = std::min(lo, e), hi = std::max(hi, e);
  EXPECT_LE(hi, amplitude + 1e-5);
  EXPECT_GE(lo, -amplitude - 1e-5);
  EXPECT_GT(hi, 0.5 * amplitude);
  EXPECT_LT(lo, -0.5 * amplitude);
  EXPECT_LT(o.summary["servo_mean_rel_error_shear"].get<double>(), 0.01);
}

TEST(BiaxialShearPaths, ACyclicShearThatLosesTheLateralStressIsInvalid) {
  // The lateral servo capped at 1e-4 1/s cannot follow 1/s axial cycles: sigma_xx leaves sigma0.
  const Outcome o = shear("cyclic_unheld", "biaxial_periodic",
                          {{"shear_path", "\"cyclic\""}, {"cyclic_amplitude", "0.004"}, {"cyclic_cycles", "1"},
                           {"servo_max_rate", "1e-4"}});
  EXPECT_EQ(o.exit_code, 4) << o.message;
  EXPECT_TRUE(has_reason(o, "did not hold the lateral stress")) << o.summary.dump();
}

TEST(BiaxialShearPaths, APathsKeysAreRefusedOnAnotherPath) {
  const Outcome a = run_text("key_other_path", edited("biaxial_periodic", {{"cyclic_amplitude", "0.01"}}));
  EXPECT_EQ(a.exit_code, 2);
  EXPECT_NE(a.message.find("biaxial_protocol.cyclic_amplitude"), std::string::npos) << a.message;
  const Outcome b = run_text("key_half_cycle", edited("biaxial_periodic", {{"shear_path", "\"cyclic\""},
                                                                          {"cyclic_cycles", "2.5"}}));
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.message.find("biaxial_protocol.cyclic_cycles"), std::string::npos) << b.message;
  const Outcome c = run_text("key_bad_path", edited("biaxial_periodic", {{"shear_path", "\"undrained\""}}));
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.message.find("shear_path"), std::string::npos) << c.message;
}

// The full reference scene with `path` in stage 4, checkpoints every 500 steps: killed (the
// runner's test hook, kill -9 of itself) 300 steps into the shear, then --resume.
void expect_exact_resume(const std::string& path, Keys keys) {
  const fs::path bin = fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d";
  keys.push_back({"shear_path", "\"" + path + "\""});
  std::string text = edited("biaxial_periodic", keys);
  text.replace(text.find("[scene]\n"), 8, "[scene]\ncheckpoint_interval = 500\n");
  const fs::path file = kRoot / ("resume_" + path + ".toml");
  fs::create_directories(kRoot);
  std::ofstream(file) << text;
  const fs::path whole = kRoot / ("resume_" + path + "_whole"), cut = kRoot / ("resume_" + path + "_cut");
  fs::remove_all(whole);
  fs::remove_all(cut);
  auto run = [&](const std::string& env, const fs::path& out, const std::string& extra) {
    const std::string cmd = env + " '" + bin.string() + "' run '" + file.string() + "' --out '" + out.string() +
                            "' --quiet" + extra + " 2>>'" + (kRoot / "resume.err").string() + "'";
    return std::system(cmd.c_str());
  };
  run("", whole, "");
  const nlohmann::json summary = nlohmann::json::parse(slurp(whole / "summary.json"));
  const long long shear_start = summary["stages"][3]["start_step"].get<long long>();
  run("CLUMP2D_TEST_INTERRUPT=kill@" + std::to_string(shear_start + 300), cut, "");
  ASSERT_TRUE(fs::exists(cut / "checkpoint.state")) << "the kill left no checkpoint";
  EXPECT_FALSE(fs::exists(cut / "summary.json"));
  run("", cut, " --resume");
  EXPECT_EQ(slurp(cut / "series.csv"), slurp(whole / "series.csv"));
  EXPECT_EQ(slurp(cut / "summary.json"), slurp(whole / "summary.json"));
  EXPECT_EQ(slurp(cut / "state_3_shear.state"), slurp(whole / "state_3_shear.state"));
}

TEST(BiaxialShearPaths, ConstantVolumeResumesExactly) {
  expect_exact_resume("constant_volume", {{"shear_strain", "0.005"}});
}

TEST(BiaxialShearPaths, CyclicResumesExactly) {
  expect_exact_resume("cyclic", {{"cyclic_amplitude", "0.002"}, {"cyclic_cycles", "2"}});
}

}  // namespace
