// Verification of the critical timestep (plugin/critical_timestep.*):
//   - one disc on a wall: dt_crit = 2 sqrt(m / kn) exactly; two equal discs: 2 sqrt(m / (2 kn));
//   - an elongated clump touching a wall at one end: the rotational row dominates, dt_crit is
//     below the translational-only value and remains a safe bound on the exact value (from the
//     eigenvalues of M^-1/2 K M^-1/2 computed here independently);
//   - stability: a 2-disc oscillator (bonded contact, so it pulls as well as pushes) stays bounded
//     at safety 0.9 and at 0.99 x the exact critical dt, and blows up at 1.01 x and 1.5 x.
//
// On ks: the Gershgorin bound is exact for the normal mode only while the tangential-rotational
// mode is slower. For a disc that mode has omega^2 = 3 ks / m on a wall (6 ks / m for two discs)
// and the bound gives (2 + sqrt 2) ks / m ((4 + 2 sqrt 2) ks / m): the normal row kn / m (2 kn / m)
// dominates for ks < kn / (2 + sqrt 2) = 0.29 kn. We use ks = 0.2 kn.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "core/contact_kinematics.hpp"
#include "core/state_io.hpp"
#include "engine_test_util.hpp"
#include "plugin/critical_timestep.hpp"

namespace clump2d {
namespace {

using test::num;

constexpr double kPi = 3.14159265358979323846;
constexpr double kR = 0.01, kRho = 2650.0, kKn = 1e7, kKs = 0.2e7;

double disc_mass() { return kRho * kPi * kR * kR; }

std::string law(const std::string& extra = "") {
  return "[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = " + num(kKn) +
         "\nks = " + num(kKs) + "\nmu = 0.5\n" + extra;
}

TEST(EngineTimestep, OneDiscOnAWallIsExact) {
  const std::string toml = "[scene]\ndensity = " + num(kRho) + "\ndt = 1e-7\nsteps = 1\n" +
                           "[[wall]]\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n[[grain]]\nelements = [[0.0, " +
                           num(kR * (1.0 - 1e-4)) + ", " + num(kR) + "]]\n" + law() +
                           "[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  setup_engines(s);
  advance(s, 1);  // the law marks the contact as touching
  const double dt = critical_timestep(s, 0.0);
  const double exact = 2.0 * std::sqrt(disc_mass() / kKn);
  std::printf("disc on wall: dt_crit %.15e, 2 sqrt(m/kn) %.15e\n", dt, exact);
  EXPECT_NEAR(dt, exact, 1e-13 * exact);  // both are one sqrt of the same ratio: round-off only
}

TEST(EngineTimestep, TwoEqualDiscsAreExact) {
  const std::string toml = "[scene]\ndensity = " + num(kRho) +
                           "\ndt = 1e-7\nsteps = 1\nallow_initial_overlap = true\n[[grain]]\nelements = [[0.0, 0.0, " +
                           num(kR) + "]]\n[[grain]]\nelements = [[" + num(2.0 * kR * (1.0 - 1e-4)) + ", 0.0, " + num(kR) +
                           "]]\n" + law() + "[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  setup_engines(s);
  advance(s, 1);
  const double dt = critical_timestep(s, 0.0);
  const double exact = 2.0 * std::sqrt(disc_mass() / (2.0 * kKn));
  std::printf("two discs: dt_crit %.15e, 2 sqrt(m/(2kn)) %.15e\n", dt, exact);
  EXPECT_NEAR(dt, exact, 1e-13 * exact);
}

TEST(EngineTimestep, ElongatedClumpIsRotationLimitedAndStillSafe) {
  // Five overlapping discs in a row (spacing 1.5 r), tilted by 0.2 rad so that only the end
  // element touches the floor: the contact has a lever arm of ~3 r about the centroid.
  const double a = 0.2;
  std::string elements;
  for (int i = 0; i < 5; ++i)
    elements += std::string(i ? ", " : "") + "[" + num(1.5 * kR * i * std::cos(a)) + ", " +
                num(kR * (1.0 - 1e-4) + 1.5 * kR * i * std::sin(a)) + ", " + num(kR) + "]";
  const std::string toml = "[scene]\ndensity = " + num(kRho) + "\ndt = 1e-7\nsteps = 1\n" +
                           "[[wall]]\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n[[grain]]\nelements = [" + elements +
                           "]\n" + law() + "[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  setup_engines(s);
  advance(s, 1);
  int touching = 0;
  Eigen::Matrix3d k = Eigen::Matrix3d::Zero();  // M^-1/2 K M^-1/2 over (x, y, theta), 1/s^2
  const double m = s.grains.mass[0], j = s.grains.inertia[0];
  for (const WallPair& p : s.wall_pairs) {
    if (!p.touching) continue;
    ++touching;
    const WallFrame f = wall_frame(s, p, wall_gap(s, p));
    for (int dir = 0; dir < 2; ++dir) {
      const Vec2 d = dir == 0 ? f.n : f.t;
      const double stiff = dir == 0 ? kKn : kKs;
      const Eigen::Vector3d row(d.x / std::sqrt(m), d.y / std::sqrt(m), cross(f.arm, d) / std::sqrt(j));
      k += stiff * row * row.transpose();
    }
  }
  ASSERT_EQ(touching, 1) << "only the end element may touch the floor";
  const double omega_max = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(k).eigenvalues().maxCoeff());
  const double exact = 2.0 / omega_max;          // central differences: stable for omega dt < 2
  const double translational = 2.0 * std::sqrt(m / kKn);  // the value a lever-arm-blind stepper gives
  const double dt = critical_timestep(s, 0.0);
  std::printf("elongated clump: dt_crit %.6e, exact %.6e, translational-only %.6e\n", dt, exact, translational);
  EXPECT_LT(exact, 0.8 * translational) << "rotation must really limit this clump";
  EXPECT_LT(dt, translational);
  EXPECT_LE(dt, exact * (1.0 + 1e-12)) << "the bound must be safe";
  // Gershgorin's row sums of two rank-1 terms in 3 DOFs exceed lambda_max by at most a factor 6
  // (||j||_1^2 <= 3 ||j||_2^2, trace <= rank * lambda_max), so dt_crit >= exact / sqrt(6).
  EXPECT_GE(dt, exact / std::sqrt(6.0));
}

// A bonded pair of equal discs (cohesion so large the contact pulls as well as pushes: a linear
// oscillator of omega^2 = 2 kn / m), released from an overlap delta0 at rest. Returns the largest
// |overlap| / delta0 over `steps` (infinity once non-finite).
double bonded_pair_amplitude(const std::string& timestep, long long steps) {
  const double delta0 = 1e-3 * kR;
  const std::string toml = "[scene]\ndensity = " + num(kRho) + "\n" + timestep +
                           "steps = 1\nallow_initial_overlap = true\n[[grain]]\nelements = [[0.0, 0.0, " + num(kR) +
                           "]]\n[[grain]]\nelements = [[" + num(2.0 * kR - delta0) + ", 0.0, " + num(kR) + "]]\n" +
                           "[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = " +
                           num(kKn) + "\nks = " + num(kKs) + "\nmu = 0.5\ncohesion = 1e300\n" +
                           (timestep.find("dt") == std::string::npos
                                ? "[[engine]]\ntype = \"critical_timestep\"\nsafety = 0.9\ninterval = 1\n"
                                : "") +
                           "[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  setup_engines(s);
  double worst = 0.0;
  for (long long i = 0; i < steps; ++i) {
    advance(s, 1);
    const double ov = 2.0 * kR - (s.grains.x[1] - s.grains.x[0]);
    if (!std::isfinite(ov) || !std::isfinite(s.grains.vx[1])) return INFINITY;
    worst = std::max(worst, std::fabs(ov) / delta0);
    if (worst > 1e3) return worst;  // blown up (stable runs stay below 7.1): stop before overflow
  }
  if (timestep.find("dt") == std::string::npos) {
    const double exact = 2.0 * std::sqrt(disc_mass() / (2.0 * kKn));
    EXPECT_NEAR(s.dt, 0.9 * exact, 1e-12 * exact) << "safety 0.9 of the exact two-disc value once in contact";
  }
  return worst;
}

TEST(EngineTimestep, TwoDiscOscillatorIsStableBelowAndUnstableAboveCritical) {
  const double crit = 2.0 * std::sqrt(disc_mass() / (2.0 * kKn));  // exact: omega dt = 2
  // Leapfrog on x'' = -omega^2 x from rest at x0 keeps |x| <= x0 / sqrt(1 - (omega dt / 2)^2):
  // 2.29 x0 at omega dt = 1.8, 7.09 x0 at 1.98. Above omega dt = 2 the amplification per step is
  // |1 - h^2/2 - sqrt((1 - h^2/2)^2 - 1)|: 1.33 at h = 2.02, 6.85 at h = 3.
  const double a09 = bonded_pair_amplitude("", 20000);
  const double a099 = bonded_pair_amplitude("dt = " + num(0.99 * crit) + "\n", 20000);
  // Above the limit on purpose (the scene says so: setup refuses 1.5 x crit without it).
  const double a101 = bonded_pair_amplitude("dt = " + num(1.01 * crit) + "\nallow_unstable_dt = true\n", 2000);
  const double a15 = bonded_pair_amplitude("dt = " + num(1.5 * crit) + "\nallow_unstable_dt = true\n", 2000);
  std::printf("bonded pair max |overlap|/delta0: safety 0.9 %.4f, 0.99 crit %.4f, 1.01 crit %.3g, 1.5 crit %.3g\n", a09,
              a099, a101, a15);
  // The first step at setup uses the conservative no-contact bound, so the 0.9 run's amplitude
  // is checked against the 0.99 bound (7.09), with 1e-6 for rounding.
  EXPECT_LT(a09, 1.0 / std::sqrt(1.0 - 0.99 * 0.99) * (1.0 + 1e-6));
  EXPECT_LT(a099, 1.0 / std::sqrt(1.0 - 0.99 * 0.99) * (1.0 + 1e-6));
  EXPECT_GT(a101, 1e3);
  EXPECT_GT(a15, 1e3);
}

// --from a state restores critical_timestep's dt only for exactly the same parameters: the state
// records them as text (ParamValues::describe), which rounded to 6 digits, so a safety moved by
// 1e-9 (the round-off replicas of validation/ensemble_check.py) restored the old dt and every
// replica ran bit-identically. Two discs that touch after a few steps: the dt of the start (assumed
// contacts) differs from the estimate on the loaded contact, so a recomputation shows.
TEST(EngineTimestep, FromStateRestoresDtOnlyForExactlyTheSameParameters) {
  auto scene = [](double safety) {
    return "[scene]\ndensity = " + num(kRho) + "\nsteps = 20\n[[grain]]\nelements = [[0.0, 0.0, " + num(kR) +
           "]]\nvelocity = [0.05, 0.0]\n[[grain]]\nelements = [[" + num(2.0 * kR + 1e-5) + ", 0.0, " + num(kR) +
           "]]\nvelocity = [-0.05, 0.0]\n" + law() +
           "[[engine]]\ntype = \"leapfrog\"\n[[engine]]\ntype = \"critical_timestep\"\nsafety = " + num(safety) + "\n";
  };
  const double safety = 0.5, moved = 0.5 * (1.0 + 1e-9);
  auto text = [](double sf) { return params_from_map(CriticalTimestep::param_specs(), {{"safety", sf}}).fingerprint(); };
  EXPECT_NE(text(safety), text(moved));
  EXPECT_NE(text(safety), text(std::nextafter(safety, 1.0)));
  EXPECT_EQ(text(safety), "safety=0.5, interval=0, contacts_per_element=2");
  const std::string path = std::string(CLUMP2D_BINARY_DIR) + "/timestep_from_state.state";
  double dt_saved = 0.0;
  {
    LoadedScene l = test::load(scene(safety));
    setup_engines(l.scene);
    advance(l.scene, 10);
    dt_saved = l.scene.dt;
    save_state_file(l.scene, path);
  }
  auto dt_from = [&](double sf, double& fresh) {
    LoadedScene l = test::load(scene(sf));
    load_state_file(l.scene, path, StateUse::continue_run);
    setup_engines(l.scene);
    fresh = sf * critical_timestep(l.scene, 2.0);  // the estimate on the loaded contact
    return l.scene.dt;
  };
  double fresh = 0.0;
  EXPECT_EQ(dt_from(safety, fresh), dt_saved);  // the same scene continues with its dt
  ASSERT_NE(fresh, dt_saved) << "the loaded contact must change the estimate for this test to tell";
  const double dt_moved = dt_from(moved, fresh);
  EXPECT_NE(dt_moved, dt_saved) << "a changed safety must not restore the dt of another safety";
  EXPECT_EQ(dt_moved, fresh);
}

}  // namespace
}  // namespace clump2d
