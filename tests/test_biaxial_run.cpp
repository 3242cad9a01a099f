// End-to-end biaxial runs through run_scene (what `clump2d run` does) on the small CI case,
// cases/biaxial/small_mu05.toml and small_mu0.toml (120 clumps, periodic cell, sigma0 = 1 MPa):
//  - friction 0.5 gives a marked peak and dilation, friction 0 much less of both (the seed
//    paper's section 5.2 trend: "for the case that friction coefficient is equal to zero,
//    dilation is negligible");
//  - summary.json's phi_max, eps_a_at_peak, dilation_at_18 and phi_residual agree with the
//    series.csv rows they are computed from (recomputed here independently);
//  - the stage snapshots exist and a run started --from the consolidated state starts at sigma0.
// The margins (8 degrees of phi_max, 0.5 % of dilation) are a fraction of the differences
// measured on these cases (38.5 vs 14.8 deg, +10.8 % vs +0.7 %) and far above their sensitivity
// to round-off; they test the trend, not the numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "protocols/observables.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

using namespace clump2d;
namespace fs = std::filesystem;

namespace {

struct Series {
  std::vector<std::string> stage;
  std::vector<double> eps_a, eps_v, sin_phi, sxx, syy;
};

Series read_series(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::istringstream ls(line);
    std::string f;
    while (std::getline(ls, f, ',')) head.push_back(f);
  }
  auto col = [&](const char* name) {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return std::size_t{0};
  };
  const std::size_t cs = col("stage"), ca = col("eps_a"), cv = col("eps_v"), cp = col("sin_phi"), cx = col("sxx"),
                    cy = col("syy");
  Series s;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::istringstream ls(line);
    std::string x;
    while (std::getline(ls, x, ',')) f.push_back(x);
    s.stage.push_back(f[cs]);
    s.eps_a.push_back(std::stod(f[ca]));
    s.eps_v.push_back(std::stod(f[cv]));
    s.sin_phi.push_back(std::stod(f[cp]));
    s.sxx.push_back(std::stod(f[cx]));
    s.syy.push_back(std::stod(f[cy]));
  }
  return s;
}

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

fs::path case_file(const char* name) { return fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "biaxial" / name; }

fs::path run_case(const char* name, const std::string& tag) {
  const fs::path out = fs::path(CLUMP2D_BINARY_DIR) / "test_biaxial_run" / tag;
  fs::remove_all(out);
  LoadedScene ls = read_scene_file(case_file(name));
  RunOptions opt;
  opt.out_dir = out;
  opt.quiet = true;
  const RunResult r = run_scene(ls, opt);
  EXPECT_EQ(r.exit_code, 0) << r.message;
  return out;
}

// The summary's shear results recomputed from the rows: max sin_phi, eps_a there, eps_v at 18 %
// by linear interpolation, mean sin_phi over the last 2 % of eps_a.
void check_summary_matches_series(const fs::path& dir) {
  const Series s = read_series(dir / "series.csv");
  const nlohmann::json j = read_json(dir / "summary.json");
  double peak = -1, at = 0, dil = NAN, last = 0;
  for (std::size_t i = 0; i < s.stage.size(); ++i) {
    if (s.stage[i] != "shear") continue;
    if (s.sin_phi[i] > peak) {
      peak = s.sin_phi[i];
      at = s.eps_a[i];
    }
    last = s.eps_a[i];
    if (std::isnan(dil) && i > 0 && s.stage[i - 1] == "shear" && s.eps_a[i - 1] <= 0.18 && s.eps_a[i] >= 0.18)
      dil = s.eps_v[i - 1] + (0.18 - s.eps_a[i - 1]) / (s.eps_a[i] - s.eps_a[i - 1]) * (s.eps_v[i] - s.eps_v[i - 1]);
  }
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < s.stage.size(); ++i)
    if (s.stage[i] == "shear" && s.eps_a[i] >= last - 0.02) {
      sum += s.sin_phi[i];
      ++n;
    }
  // The series holds 10 significant digits: compare at 1e-8.
  EXPECT_NEAR(j["sin_phi_max"].get<double>(), peak, 1e-8);
  EXPECT_NEAR(j["phi_max_deg"].get<double>(), std::asin(peak) * 180 / M_PI, 1e-6);
  EXPECT_NEAR(j["eps_a_at_peak"].get<double>(), at, 1e-8);
  ASSERT_FALSE(j["dilation_at_18"].is_null());
  EXPECT_NEAR(j["dilation_at_18"].get<double>(), dil, 1e-8);
  EXPECT_NEAR(j["phi_residual_deg"].get<double>(), std::asin(sum / n) * 180 / M_PI, 1e-6);
  // Provenance the issue asks for.
  for (const char* key : {"case_sha256", "seed", "steps", "version", "dt_s", "inertial_number"})
    EXPECT_TRUE(j.contains(key)) << key;
  // The wall time goes beside it (timing.json), so that summary.json is reproducible bit for bit.
  const nlohmann::json t = read_json(dir / "timing.json");
  for (const char* key : {"wall_time_s", "cpu_time_s", "threads"}) EXPECT_TRUE(t.contains(key)) << key;
  EXPECT_GT(t["wall_time_s"].get<double>(), 0.0);
  EXPECT_LT(j["inertial_number"].get<double>(), 1e-3);
  EXPECT_NEAR(last, 0.2, 0.002);  // stopped at the target strain (one output interval at most)
}

}  // namespace

TEST(BiaxialRun, FrictionGivesPeakAndDilationAndSummaryMatchesSeries) {
  const fs::path rough = run_case("small_mu05.toml", "mu05");
  const fs::path smooth = run_case("small_mu0.toml", "mu0");
  check_summary_matches_series(rough);
  check_summary_matches_series(smooth);
  const nlohmann::json a = read_json(rough / "summary.json"), b = read_json(smooth / "summary.json");
  const double phi_a = a["phi_max_deg"], phi_b = b["phi_max_deg"];
  const double dil_a = a["dilation_at_18"], dil_b = b["dilation_at_18"];
  std::printf("mu 0.5: phi_max %.2f deg at eps_a %.3f, residual %.2f deg, dilation at 18%% %.3f %%, servo max err %.3f %%\n",
              phi_a, a["eps_a_at_peak"].get<double>(), a["phi_residual_deg"].get<double>(), 100 * dil_a,
              100 * a["servo_max_rel_error_shear"].get<double>());
  std::printf("mu 0  : phi_max %.2f deg at eps_a %.3f, residual %.2f deg, dilation at 18%% %.3f %%, servo max err %.3f %%\n",
              phi_b, b["eps_a_at_peak"].get<double>(), b["phi_residual_deg"].get<double>(), 100 * dil_b,
              100 * b["servo_max_rel_error_shear"].get<double>());
  EXPECT_GT(phi_a, phi_b + 8.0);
  EXPECT_GT(dil_a, dil_b + 0.005);
  EXPECT_GT(dil_a, 0.0);  // the rough sample dilates
  // A peak: the maximum stands above the residual.
  EXPECT_GT(phi_a, a["phi_residual_deg"].get<double>() + 2.0);
  // The servo held the lateral stress within 1 % of sigma0 at every step of shear.
  EXPECT_LT(a["servo_max_rel_error_shear"].get<double>(), 0.01);

  // Snapshots at the end of every stage, and a restart from the consolidated state (what
  // `clump2d run ... --from STATE` does): the new run starts in shear at sigma0 with zero strain.
  for (const char* f : {"state_0_compact.state", "state_1_equilibrate.state", "state_2_consolidate.state",
                        "state_3_shear.state", "snapshot_2_consolidate_grains.vtp"})
    EXPECT_TRUE(fs::exists(rough / f)) << f;
  std::ifstream in(case_file("small_mu05.toml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string t = text.str();
  const std::string key = "type = \"biaxial_protocol\"\n";
  t.replace(t.find(key), key.size(), key + "start_stage = \"shear\"\n");
  t.replace(t.find("shear_strain = 0.2"), 18, "shear_strain = 0.005");
  LoadedScene ls = read_scene_text(t, "<restart>", case_file("small_mu05.toml").parent_path());
  RunOptions opt;
  opt.out_dir = fs::path(CLUMP2D_BINARY_DIR) / "test_biaxial_run" / "restart";
  fs::remove_all(opt.out_dir);
  opt.quiet = true;
  opt.from_state = rough / "state_2_consolidate.state";
  ASSERT_EQ(run_scene(ls, opt).exit_code, 0);
  const Series r = read_series(opt.out_dir / "series.csv");
  ASSERT_GE(r.stage.size(), 2u);
  EXPECT_EQ(r.stage.front(), "shear");
  EXPECT_NEAR(r.eps_a.front(), 0.0, 1e-12);
  EXPECT_NEAR(r.eps_v.front(), 0.0, 1e-12);
  // The state was saved right after consolidation met |sigma/sigma0 - 1| <= 1 %; the restart
  // recomputes the forces from the same positions, and the state does carry the shear springs.
  EXPECT_NEAR(r.sxx[1] / 1e6, 1.0, 0.02);
  EXPECT_NEAR(r.eps_a.back(), 0.005, 0.001);
}
