// Particle-level cross-check against LIGGGHTS 3.8 (label liggghts): the same scene, law
// (liggghts_hooke_stiffness vs pair gran hooke/stiffness tangential history; liggghts_hertz vs gran
// model hertz tangential history) and dt, run natively in
// process and in LIGGGHTS through validation/liggghts/run_case.py (2-D fix rigid, setup a).
//
// What is compared and why it can be compared tightly:
//  * positions and angles at every output step: the native leapfrog and LIGGGHTS' velocity Verlet
//    (fix rigid) produce the same positions x(n) when the run starts without contact forces, and the
//    law is the same term by term, so the only differences are round-off, LIGGGHTS' Richardson
//    quaternion update and its mapping of the initial spin through atom velocities;
//  * velocities and spins only after the grains have separated: during contact the native series
//    holds v(n+1/2) and LIGGGHTS v(n), which differ by a dt/2 by construction;
//  * the restitution (kinetic energy after / before), which involves m_eff, gamma_n and limitForce.
// Tolerance: 1e-4 relative (the figure), relative to the displacement scale of the run
// (travel of the fastest grain) for positions, to the initial speed for velocities, to
// max(|omega|, speed / smallest radius) for spins.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

namespace fs = std::filesystem;
using namespace clump2d;

namespace {

const fs::path kSource = CLUMP2D_SOURCE_DIR;
const fs::path kBinary = fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d";

struct GrainRow {
  double x, y, theta, vx, vy, omega;
};
using Trajectory = std::map<long long, std::vector<GrainRow>>;

bool have_liggghts() { return std::system("command -v liggghts > /dev/null 2>&1") == 0; }

Trajectory read_grains_csv(const fs::path& path) {
  Trajectory t;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f;
    std::vector<double> v;
    while (std::getline(ss, f, ',')) v.push_back(std::stod(f));
    if (v.size() != 8) continue;
    auto& row = t[static_cast<long long>(v[0])];
    const std::size_t g = static_cast<std::size_t>(v[1]);
    if (row.size() <= g) row.resize(g + 1);
    row[g] = {v[2], v[3], v[4], v[5], v[6], v[7]};
  }
  return t;
}

Trajectory run_liggghts(const std::string& case_name) {
  const fs::path scene = kSource / "validation/liggghts/cases" / (case_name + ".toml");
  // In this build's directory: two builds running the suite at once do not share a scratch path.
  const fs::path out = fs::path(CLUMP2D_BINARY_DIR) / "liggghts_particles" / case_name;
  fs::remove_all(out);
  fs::create_directories(out.parent_path());
  // The driver's wrapper runs it as the module validation.liggghts.run_case with the repository on
  // PYTHONPATH (the package's entry point; validation/README.md).
  const std::string cmd = (kSource / "validation/liggghts/run_case").string() + " " + scene.string() + " --out " +
                          out.string() + " --clump2d " + kBinary.string() + " > " + (out.string() + ".log") + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "run_case failed: see " << out << ".log";
  return read_grains_csv(out / "grains.csv");
}

double kinetic(const Scene& s, const std::vector<GrainRow>& g) {
  double e = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    e += 0.5 * s.grains.mass[i] * (g[i].vx * g[i].vx + g[i].vy * g[i].vy) + 0.5 * s.grains.inertia[i] * g[i].omega * g[i].omega;
  return e;
}

bool any_touching(const Scene& s) {
  for (const ElementPair& p : s.pairs)
    if (p.touching) return true;
  return false;
}

struct Measured {
  double position = 0, angle = 0, velocity = 0, spin = 0, restitution = 0;
  bool had_contact = false;
};

Measured compare_case(const std::string& case_name) {
  Measured m;
  const Trajectory lig = run_liggghts(case_name);
  EXPECT_FALSE(lig.empty());
  if (lig.empty()) return m;
  LoadedScene loaded = read_scene_file(kSource / "validation/liggghts/cases" / (case_name + ".toml"));
  Scene& s = loaded.scene;
  setup_engines(s);
  const std::size_t n = s.grains.size();
  double v0 = 0, rmin = 1e300, w0 = 0;
  for (std::size_t g = 0; g < n; ++g) {
    v0 = std::max(v0, std::hypot(s.grains.vx[g], s.grains.vy[g]));
    w0 = std::max(w0, std::fabs(s.grains.omega[g]));
  }
  for (double r : s.elements.radius) rmin = std::min(rmin, r);
  const double travel = v0 * s.dt * static_cast<double>(s.max_steps);
  const double spin_scale = std::max(w0, v0 / rmin);
  std::vector<GrainRow> start(n);
  for (std::size_t g = 0; g < n; ++g)
    start[g] = {s.grains.x[g], s.grains.y[g], s.grains.theta[g], s.grains.vx[g], s.grains.vy[g], s.grains.omega[g]};
  const double ke0 = kinetic(s, start);

  const long long every = loaded.settings.output_interval;
  bool separated_after_contact = false;
  for (const auto& [step, rows] : lig) {
    if (step > s.step) advance(s, step - s.step);
    EXPECT_EQ(rows.size(), n);
    if (rows.size() != n) break;
    if (any_touching(s)) m.had_contact = true;
    for (std::size_t g = 0; g < n; ++g) {
      m.position = std::max(m.position, std::hypot(s.grains.x[g] - rows[g].x, s.grains.y[g] - rows[g].y) / travel);
      m.angle = std::max(m.angle, std::fabs(s.grains.theta[g] - rows[g].theta));
    }
    separated_after_contact = m.had_contact && !any_touching(s);
    (void)every;
  }
  EXPECT_TRUE(m.had_contact) << case_name << ": the grains never touched";
  EXPECT_TRUE(separated_after_contact) << case_name << ": the grains are still in contact at the end";
  const auto& last = lig.rbegin()->second;
  std::vector<GrainRow> native(n);
  for (std::size_t g = 0; g < n; ++g) {
    native[g] = {s.grains.x[g], s.grains.y[g], s.grains.theta[g], s.grains.vx[g], s.grains.vy[g], s.grains.omega[g]};
    m.velocity = std::max(m.velocity, std::hypot(native[g].vx - last[g].vx, native[g].vy - last[g].vy) / v0);
    m.spin = std::max(m.spin, std::fabs(native[g].omega - last[g].omega) / spin_scale);
  }
  m.restitution = std::fabs(kinetic(s, native) - kinetic(s, last)) / ke0;
  // Angles relative to the spin scale over the run (rad): the rotation the run produces.
  m.angle /= std::max(1e-300, spin_scale * s.dt * static_cast<double>(s.max_steps));
  std::printf("%s: max |dx|/travel %.3g, |dtheta|/rotation scale %.3g, |dv|/v0 %.3g, |domega|/scale %.3g, "
              "|dKE|/KE0 %.3g\n",
              case_name.c_str(), m.position, m.angle, m.velocity, m.spin, m.restitution);
  return m;
}

void expect_agreement(const Measured& m) {
  const double tol = 1e-4;
  EXPECT_LT(m.position, tol);
  EXPECT_LT(m.angle, tol);
  EXPECT_LT(m.velocity, tol);
  EXPECT_LT(m.spin, tol);
  EXPECT_LT(m.restitution, tol);
}

class LiggghtsParticles : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_liggghts()) GTEST_SKIP() << "liggghts not installed (apt-get install liggghts)";
    if (!fs::exists(kBinary)) GTEST_SKIP() << "clump2d binary not built at " << kBinary;
  }
};

}  // namespace

TEST_F(LiggghtsParticles, TwoDiscNormalImpactWithDamping) { expect_agreement(compare_case("two_disc_normal")); }

TEST_F(LiggghtsParticles, ObliqueImpactWithFriction) { expect_agreement(compare_case("oblique_disc")); }

TEST_F(LiggghtsParticles, DimerClumpImpact) { expect_agreement(compare_case("dimer_impact")); }

TEST_F(LiggghtsParticles, DiscOnBlockedClump) { expect_agreement(compare_case("disc_on_fixed_clump")); }

// liggghts_hertz against pair gran model hertz tangential history (restitution dashpot).
TEST_F(LiggghtsParticles, HertzObliqueImpactWithFriction) { expect_agreement(compare_case("hertz_oblique_disc")); }

TEST_F(LiggghtsParticles, HertzDimerClumpImpact) { expect_agreement(compare_case("hertz_dimer_impact")); }

// rolling_resistance against rolling_friction epsd2 (with hooke/stiffness).
TEST_F(LiggghtsParticles, RollingResistanceObliqueImpact) { expect_agreement(compare_case("rolling_oblique_disc")); }

TEST_F(LiggghtsParticles, RollingResistanceDimerClumpImpact) { expect_agreement(compare_case("rolling_dimer_impact")); }
