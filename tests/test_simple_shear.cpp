// simple_shear_protocol (standalone/protocols/simple_shear_protocol.*), label biaxial: 36 trimers
// consolidated to 4 MPa by the biaxial protocol (end_stage = "consolidate"), then sheared by
// skewing the periodic cell at constant normal stress.
//   - The flip changes nothing physical: two copies of the run, one flipping the cell at half a
//     width of lean and one not, step in lockstep; the step after the flip gives the same forces
//     and Love stress to round-off (the images are the same lattice in another basis).
//   - A run to gamma = 1.5 is valid, flips the cell, holds sigma_yy at sigma_n, mobilises a
//     positive stress ratio of a frictional packing, and reports its own curve in summary.json.
//   - A servo capped too low to follow the dilation lets sigma_yy run away: the run is invalid
//     (exit 4) with the measured error and the tolerance in the reason.
//   - Without flips: a shear_strain beyond the cell's lean limit is refused at setup (InputError),
//     and a cell that reaches the limit while running stops there, marked invalid.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/input_error.hpp"
#include "core/state_io.hpp"
#include "protocols/biaxial_measure.hpp"
#include "protocols/simple_shear_protocol.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

namespace {

namespace fs = std::filesystem;
using namespace clump2d;

const fs::path kSource = CLUMP2D_SOURCE_DIR;
const fs::path kRoot = fs::path(CLUMP2D_BINARY_DIR) / "test_simple_shear";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

std::string replace(std::string t, const std::string& from, const std::string& to) {
  const std::size_t at = t.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) t.replace(at, from.size(), to);
  return t;
}

// The consolidated state (once per process) and the simple-shear scene text.
const fs::path& consolidated() {
  static const fs::path state = [] {
    const std::string t = slurp(kSource / "cases/tests/stability/sigma0_4MPa.toml");
    std::string prep = replace(t, "snapshots = false", "snapshots = true");
    prep = replace(prep, "boundary = \"periodic\"", "boundary = \"periodic\"\nend_stage = \"consolidate\"");
    const fs::path scene = kRoot / (std::string("prep_") + ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".toml");
    std::ofstream(scene) << prep;
    LoadedScene ls = read_scene_file(scene);
    RunOptions opt;
    // One directory per test: ctest runs each test of this file as its own process, side by side.
    opt.out_dir = kRoot / (std::string("prep_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    opt.quiet = true;
    EXPECT_EQ(run_scene(ls, opt).exit_code, 0);
    return opt.out_dir / "state_2_consolidate.state";
  }();
  return state;
}

std::string shear_scene(double gamma_end, bool flip, const std::string& extra = "") {
  const std::string t = slurp(kSource / "cases/tests/stability/sigma0_4MPa.toml");
  const std::size_t a = t.find("[[engine]]\ntype = \"biaxial_protocol\"");
  const std::size_t b = t.find("[[engine]]\ntype = \"local_damping\"");
  return t.substr(0, a) + "[[engine]]\ntype = \"simple_shear_protocol\"\nsigma_n = 4e6\nshear_rate = 1.0\nshear_strain = " +
         std::to_string(gamma_end) + "\nrecord_interval = 500\nflip = " + (flip ? "true" : "false") + "\n" + extra + "\n" + t.substr(b);
}

LoadedScene load(const std::string& text, const std::string& name) {
  fs::create_directories(kRoot);
  const fs::path scene = kRoot / (name + ".toml");
  std::ofstream(scene) << text;
  LoadedScene ls = read_scene_file(scene);
  load_state_file(ls.scene, consolidated(), StateUse::continue_run);
  setup_engines(ls.scene);
  return ls;
}

const SimpleShearProtocol& protocol(const Scene& s) {
  for (const auto& e : s.engines)
    if (const auto* p = dynamic_cast<const SimpleShearProtocol*>(e.get())) return *p;
  throw std::logic_error("no simple_shear_protocol");
}

TEST(SimpleShear, TheCellFlipChangesNothingPhysical) {
  LoadedScene a = load(shear_scene(1.0, true), "flip_on"), b = load(shear_scene(1.0, false), "flip_off");
  Scene &sa = a.scene, &sb = b.scene;
  long long k = 0;
  while (protocol(sa).flips() == 0 && k < 2000000) {
    step_once(sa);
    step_once(sb);
    ++k;
  }
  ASSERT_EQ(protocol(sa).flips(), 1) << "no flip within " << k << " steps";
  EXPECT_EQ(protocol(sb).flips(), 0);
  // Up to the flip the two runs are the same run.
  EXPECT_EQ(sa.grains.x, sb.grains.x);
  EXPECT_LT(std::fabs(sa.cell.h.xy), 0.5 * sa.cell.h.xx + 1e-12);
  EXPECT_GT(sb.cell.h.xy, 0.5 * sb.cell.h.xx);
  // The step after: the collider lists the pairs on the flipped basis.
  step_once(sa);
  step_once(sb);
  const double area = std::fabs(sa.cell.h.det());
  const Stress2 ta = love_stress(sa, area, true), tb = love_stress(sb, std::fabs(sb.cell.h.det()), true);
  EXPECT_NEAR(std::fabs(area / sb.cell.h.det()), 1.0, 1e-12);
  const double scale = std::fabs(tb.yy);
  EXPECT_NEAR(ta.xx, tb.xx, 1e-9 * scale);
  EXPECT_NEAR(ta.yy, tb.yy, 1e-9 * scale);
  EXPECT_NEAR(ta.xy, tb.xy, 1e-9 * scale);
  double fmax = 0.0, dmax = 0.0;
  for (std::size_t g = 0; g < sa.grains.size(); ++g) {
    fmax = std::max(fmax, std::hypot(sb.grains.fx[g], sb.grains.fy[g]));
    dmax = std::max(dmax, std::hypot(sa.grains.fx[g] - sb.grains.fx[g], sa.grains.fy[g] - sb.grains.fy[g]));
  }
  EXPECT_LT(dmax, 1e-9 * fmax) << "grain forces after the flip differ by " << dmax / fmax;
  std::printf("flip at step %lld: stress differs by %.2g, forces by %.2g (relative)\n", k,
              std::max({std::fabs(ta.xx - tb.xx), std::fabs(ta.yy - tb.yy), std::fabs(ta.xy - tb.xy)}) / scale, dmax / fmax);
}

TEST(SimpleShear, ARunToGammaOneAndAHalfIsValidAndReportsItsCurve) {
  fs::create_directories(kRoot);
  const fs::path scene = kRoot / "long.toml";
  std::ofstream(scene) << shear_scene(1.5, true);
  LoadedScene ls = read_scene_file(scene);
  RunOptions opt;
  opt.out_dir = kRoot / "long";
  opt.from_state = consolidated();
  opt.quiet = true;
  const RunResult r = run_scene(ls, opt);
  ASSERT_EQ(r.exit_code, 0) << r.message;
  const auto j = nlohmann::json::parse(slurp(opt.out_dir / "summary.json"));
  EXPECT_TRUE(j["valid"].get<bool>());
  EXPECT_EQ(j["stop_reason"], "simple_shear_protocol: gamma reached shear_strain");
  EXPECT_FALSE(j.contains("phi_max_deg")) << "no biaxial metrics for a simple shear";
  const auto& c = j["simple_shear"];
  EXPECT_GE(c["gamma_final"].get<double>(), 1.5);
  EXPECT_GE(c["flips"].get<int>(), 1);
  EXPECT_NEAR(c["sigma_yy_final_Pa"].get<double>() / 4e6, 1.0, 0.02);
  EXPECT_LT(c["normal_stress_mean_rel_error"].get<double>(), 0.10) << "the valid run holds sigma_n";
  std::printf("mean |sigma_yy/sigma_n - 1| = %.4f (max %.3f), tolerance 0.10\n",
              c["normal_stress_mean_rel_error"].get<double>(), c["normal_stress_max_rel_error"].get<double>());
  // The mobilised ratio past the first 0.2 of strain: positive, of the order of a frictional
  // packing's (mu = 0.5; 36 grains are noisy).
  const auto& g = c["gamma"];
  const auto& ratio = c["tau_over_sigma_n"];
  ASSERT_EQ(g.size(), ratio.size());
  ASSERT_GT(g.size(), 100u);
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g[i].get<double>() > 0.2) {
      sum += ratio[i].get<double>();
      ++n;
    }
  const double mean = sum / n;
  EXPECT_GT(mean, 0.2);
  EXPECT_LT(mean, 1.2);
  EXPECT_GT(c["eps_v_final"].get<double>(), 0.0) << "a dense packing dilates in shear";
  std::printf("gamma %.3f, %d flips, mean tau/sigma_n %.3f past gamma 0.2, eps_v %.4f\n", c["gamma_final"].get<double>(),
              c["flips"].get<int>(), mean, c["eps_v_final"].get<double>());
}

TEST(SimpleShear, ASigmaNThatRunsAwayIsInvalid) {
  // A servo capped at 1e-4 1/s cannot open the cell as the dense packing dilates (the shear rate is
  // 1/s): sigma_yy climbs far above sigma_n, as in the report of a "valid" run at 19 x sigma_n.
  fs::create_directories(kRoot);
  const fs::path scene = kRoot / "runaway.toml";
  std::ofstream(scene) << shear_scene(0.1, true, "servo_max_rate = 1e-4\n");
  LoadedScene ls = read_scene_file(scene);
  RunOptions opt;
  opt.out_dir = kRoot / "runaway";
  opt.from_state = consolidated();
  opt.quiet = true;
  const RunResult r = run_scene(ls, opt);
  EXPECT_EQ(r.exit_code, 4) << r.message;
  const auto j = nlohmann::json::parse(slurp(opt.out_dir / "summary.json"));
  EXPECT_FALSE(j["valid"].get<bool>());
  const std::string reasons = j["invalid_reasons"].dump();
  EXPECT_NE(reasons.find("did not hold the normal stress: mean |sigma_yy/sigma_n - 1| = "), std::string::npos) << reasons;
  EXPECT_NE(reasons.find("above normal_stress_tolerance = 10.0 %"), std::string::npos) << reasons;
  const auto& c = j["simple_shear"];
  EXPECT_GT(c["normal_stress_mean_rel_error"].get<double>(), 0.10);
  std::printf("runaway: sigma_yy / sigma_n at the end %.2f, mean error %.3f\n", c["sigma_yy_final_Pa"].get<double>() / 4e6,
              c["normal_stress_mean_rel_error"].get<double>());
}

TEST(SimpleShear, WithoutFlipsAStrainBeyondTheLeanLimitIsRefusedAtSetup) {
  fs::create_directories(kRoot);
  const fs::path scene = kRoot / "no_flip_far.toml";
  std::ofstream(scene) << shear_scene(20.0, false);
  LoadedScene ls = read_scene_file(scene);
  load_state_file(ls.scene, consolidated(), StateUse::continue_run);
  try {
    setup_engines(ls.scene);
    ADD_FAILURE() << "setup accepted shear_strain = 20 without flips";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "engine.simple_shear_protocol.shear_strain");
    EXPECT_NE(std::string(e.what()).find("cannot be reached with flip = false"), std::string::npos) << e.what();
  }
}

TEST(SimpleShear, WithoutFlipsACellAtTheLeanLimitStopsMarked) {
  // Within the predicted limit at setup, then leaned (as a dilation would) to just above the
  // collider's narrowest cell: the next step stops the run, and the result says why.
  LoadedScene a = load(shear_scene(1.0, false), "lean_stop");
  Scene& s = a.scene;
  const double target_width = 1.005 * 3.0 * s.pair_range;  // m, between the collider's limit and the stop's margin
  const double det = std::fabs(s.cell.h.det());
  s.cell.h.xy = std::sqrt(det * det / (target_width * target_width) - s.cell.h.yy * s.cell.h.yy);
  s.pairs_valid = false;
  step_once(s);
  EXPECT_TRUE(s.stop_requested);
  EXPECT_NE(s.stop_reason.find("lean limit"), std::string::npos) << s.stop_reason;
  const std::vector<std::string> why = protocol(s).invalid_reasons();
  ASSERT_FALSE(why.empty());
  EXPECT_NE(why.front().find("too narrow for the collider to bin"), std::string::npos) << why.front();
}

}  // namespace
