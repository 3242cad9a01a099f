// Blow-up detection (label stability): a timestep above the stability limit must stop the run with
// exit code 3 and a clear message, not write a series of garbage; the same case just below the
// limit runs to the end and conserves energy.
//
// The case is one where critical_timestep's bound is tight: N = 10 equal discs in a row between
// two fixed walls, every contact pre-compressed by the same overlap (a static equilibrium), the
// middle disc nudged. Frictionless (mu = 0), so only the normal springs act. The stiffness matrix
// is kn/m times the tridiagonal [-1, 2, -1] with both ends fixed: its largest eigenvalue is
// 2 (1 + cos(pi / (N + 1))) kn/m = 3.919 kn/m, and the Gershgorin row bound critical_timestep
// uses is 4 kn/m (tangential rows, ks = 0.1 kn, stay below it), so dt_crit(bound) is within 1 % of
// the true 2 / omega_max. The unstable run's safety is 1.5 sqrt(4 / 3.919) = 1.515, so that
// dt = 1.5 x the TRUE critical value: omega_max dt = 3 > 2, leapfrog's amplification factor is
// the larger root of z^2 + 7 z + 1 (6.85 per step) and the nudge (and roundoff) grows without
// bound; with safety 0.9, omega_max dt = 1.78 < 2: stable. interval = 1 makes the timestep engine
// use the actual contacts from step 1 on (at setup no contact has been evaluated yet).
// TimestepIsTheComputedCriticalValue checks, in process on the same scene, that the dt the engine
// runs with after step 1 is critical_timestep's value x safety and stands in the stated ratio to the
// true 2 / omega_max, so the two runs below test the computed critical timestep, not a guess.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "plugin/critical_timestep.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kBinary = fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

constexpr int kDiscs = 10;
constexpr double kR = 0.01, kOverlap = 1e-3 * kR;  // m
constexpr double kKn = 1e6, kRho = 1000.0;        // N/m per m, kg/m^3

// Largest eigenvalue of the row's stiffness matrix over kn/m (see the header) and the ratio of the
// Gershgorin bound's dt_crit to the true one.
const double kLambdaMax = 2.0 * (1.0 + std::cos(M_PI / (kDiscs + 1)));
const double kBoundOverTrue = std::sqrt(kLambdaMax / 4.0);
// dt = 1.5 x the true critical value.
const double kUnstableSafety = 1.5 / kBoundOverTrue;

std::string row_scene(double safety) {
  std::ostringstream o;
  o.precision(17);
  const double pitch = 2.0 * kR - kOverlap, left = 0.0, right = 2.0 * kR * kDiscs - kOverlap * (kDiscs + 1);
  o << "[scene]\nname = \"disc_row\"\ndensity = 1000.0\nsteps = 20000\noutput_interval = 100\n"
       "allow_initial_overlap = true\nsnapshots = false\n";
  // Above the critical timestep on purpose: the scene says so (else setup refuses safety > 1).
  if (safety > 1.0) o << "allow_unstable_dt = true\n";
  o << "\n";
  o << "[[wall]]\nname = \"left\"\npoint = [" << left << ", 0.0]\nnormal = [1.0, 0.0]\n";
  o << "[[wall]]\nname = \"right\"\npoint = [" << right << ", 0.0]\nnormal = [-1.0, 0.0]\n\n";
  for (int i = 0; i < kDiscs; ++i) {
    const double x = left + kR - kOverlap + i * pitch;
    o << "[[grain]]\nelements = [[" << x << ", 0.0, " << kR << "]]\n";
    // The nudge: amplitude v / omega ~ 1e-6 m, a tenth of the pre-compression, so the stable run's
    // contacts stay closed.
    if (i == kDiscs / 2) o << "velocity = [0.002, 0.0]\n";
  }
  o << "\n[[engine]]\ntype = \"verlet_collider\"\n"
       "[[engine]]\ntype = \"linear_spring\"\nkn = 1e6\nks = 1e5\nmu = 0.0\n"
       "[[engine]]\ntype = \"leapfrog\"\n"
       "[[engine]]\ntype = \"critical_timestep\"\nsafety = "
    << safety << "\ninterval = 1\n";
  return o.str();
}

struct RunOut {
  int code;
  std::string err;
  fs::path out;
};

RunOut run(double safety, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("clump2d_blowup_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scene = dir / "scene.toml", out = dir / "out", err = dir / "stderr";
  std::ofstream(scene) << row_scene(safety);
  const std::string cmd = "'" + kBinary.string() + "' run '" + scene.string() + "' --out '" + out.string() +
                          "' --quiet >/dev/null 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(err), out};
}

TEST(StabilityBlowUp, TimestepIsTheComputedCriticalValue) {
  const double m = kRho * M_PI * kR * kR;                         // kg/m
  const double true_crit = 2.0 / std::sqrt(kLambdaMax * kKn / m);  // s
  for (const double safety : {kUnstableSafety, 0.9}) {
    clump2d::LoadedScene l = clump2d::read_scene_text(row_scene(safety), "<disc row>", ".");
    clump2d::Scene& s = l.scene;
    clump2d::setup_engines(s);
    clump2d::advance(s, 2);  // step 0 evaluates the contacts, step 1 recomputes dt from them
    const double computed = clump2d::critical_timestep(s, 0.0);
    std::printf("safety %.4f: dt %.6g s, computed dt_crit %.6g s, true 2/omega_max %.6g s, dt / true %.4f\n", safety,
                s.dt, computed, true_crit, s.dt / true_crit);
    EXPECT_NEAR(s.dt, safety * computed, 1e-12 * s.dt);
    EXPECT_NEAR(computed, kBoundOverTrue * true_crit, 1e-9 * true_crit);
    EXPECT_NEAR(s.dt / true_crit, safety * kBoundOverTrue, 1e-9);
  }
}

TEST(StabilityBlowUp, TimestepAboveTheLimitStopsWithExitCode3AndNoResults) {
  ASSERT_TRUE(fs::exists(kBinary)) << "build the clump2d target first: " << kBinary;
  const RunOut r = run(kUnstableSafety, "unstable");
  std::printf("safety %.4f (1.5 x the true dt_crit): exit %d, %s", kUnstableSafety, r.code, r.err.c_str());
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("numerical blow-up at step"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("timestep is too large"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(r.out / "summary.json"));
  EXPECT_FALSE(fs::exists(r.out / "series.csv"));
  EXPECT_FALSE(fs::exists(r.out / ".series.csv.partial"));
}

TEST(StabilityBlowUp, TimestepBelowTheLimitRunsAndConservesEnergy) {
  ASSERT_TRUE(fs::exists(kBinary)) << "build the clump2d target first: " << kBinary;
  const RunOut r = run(0.9, "stable");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(r.out / "summary.json"));
  std::istringstream in(slurp(r.out / "series.csv"));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::istringstream h(line);
    for (std::string f; std::getline(h, f, ',');) names.push_back(f);
  }
  const auto c_err = std::find(names.begin(), names.end(), "energy_error") - names.begin();
  const auto c_ov = std::find(names.begin(), names.end(), "max_overlap_ratio") - names.begin();
  const auto c_dt = std::find(names.begin(), names.end(), "dt") - names.begin();
  ASSERT_LT(static_cast<std::size_t>(c_err), names.size());
  double worst = 0.0, max_ov = 0.0, dt = 0.0, lo = 1e300, hi = -1e300;
  int rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::istringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    const double e = std::stod(f[c_err]);
    worst = std::max(worst, std::fabs(e));
    if (std::stoll(f[0]) > 0) {
      lo = std::min(lo, e);
      hi = std::max(hi, e);
    }
    max_ov = std::max(max_ov, std::stod(f[c_ov]));
    dt = std::stod(f[c_dt]);
    ++rows;
  }
  // Analytic: the Gershgorin bound is 4 kn/m, so dt = 0.9 * 2 / sqrt(4 kn/m) = 0.9 sqrt(m/kn).
  const double m = 1000.0 * M_PI * kR * kR;
  std::printf("safety 0.9: %d rows, dt %.6g s (0.9 sqrt(m/kn) = %.6g s), max |energy_error| %.3e, drift after step 1 "
              "%.3e, max overlap %.4g r\n",
              rows, dt, 0.9 * std::sqrt(m / 1e6), worst, hi - lo, max_ov);
  EXPECT_NEAR(dt, 0.9 * std::sqrt(m / 1e6), 1e-6 * dt) << "the bound is not the one the header derives";
  // No dissipation: leapfrog conserves the time-centred kinetic + elastic energy of linear springs
  // exactly while the contact set and dt are fixed, so after step 1 the error column may move only
  // by roundoff accumulated over 2e4 steps. Step 0 runs at setup's dt (no contact evaluated yet:
  // the assumed-contacts bound, 2.3x smaller); the switch to the actual bound at step 1 leaves the
  // half-step velocities of the old dt in the ledger once, a constant offset of O(v dt / overlap)
  // (measured 3.9e-4), which the 1e-3 bound on |energy_error| covers.
  EXPECT_LT(hi - lo, 1e-9);
  EXPECT_LT(worst, 1e-3);
  // Pre-compression 1e-3 r plus the nudge's amplitude ~1e-4 r: the overlap stays near 1e-3 r.
  EXPECT_LT(max_ov, 2e-3);
  EXPECT_GT(max_ov, 0.5e-3) << "the contacts opened: the nudge is too large for the pre-compression";
}

}  // namespace
