// Verification, friction (2-D analogues of Chung & Ooi 2011 tests 3 and 5/6 of the native-engine
// issue):
//   3. oblique impact of a disc on a wall with Coulomb friction over a sweep of incidence angles:
//      in the gross-sliding regime (tan alpha > 6 mu for e = 1: the contact point never stops
//      slipping) the rebound tangential velocity and the spin follow the rigid-body impulse
//      solution, vt' = vt - mu (1 + e) vn, omega' = -mu (1 + e) vn m r / I = -4 mu vn / r;
//      below it (sticking) the rebound is bounded by Coulomb and by energy;
//   4. slide-to-roll of a disc on a floor under gravity: the final speed is 2/3 of the initial.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine_test_util.hpp"

namespace clump2d {
namespace {

using test::num;

constexpr double kPi = 3.14159265358979323846;
constexpr double kR = 0.01;      // m
constexpr double kRho = 2650.0;  // kg/m^3
constexpr double kKn = 1e7;      // N/m^2 (per m of thickness)
constexpr double kKs = 1e7;      // N/m^2
constexpr double kMu = 0.1;      // element-wall friction (wall_mu absent = mu)

double disc_mass() { return kRho * kPi * kR * kR; }

std::string floor_scene(double dt, double y0, double vx, double vy, double mu, bool gravity) {
  return "[scene]\ndensity = " + num(kRho) + "\ndt = " + num(dt) + "\nsteps = 100000000\n" +
         "[[wall]]\nname = \"bottom\"\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n" +
         "[[grain]]\nelements = [[0.0, " + num(y0) + ", " + num(kR) + "]]\nvelocity = [" + num(vx) + ", " + num(vy) +
         "]\n" + "[[engine]]\ntype = \"verlet_collider\"\n" + "[[engine]]\ntype = \"linear_spring\"\nkn = " +
         num(kKn) + "\nks = " + num(kKs) + "\nmu = " + num(mu) + "\n" +
         (gravity ? "[[engine]]\ntype = \"gravity\"\nacceleration = [0.0, -9.81]\n" : "") +
         "[[engine]]\ntype = \"leapfrog\"\n";
}

struct Rebound {
  double vx, vy, omega;
};

Rebound oblique(double alpha_deg, double vn, double dt) {
  const double g0 = 0.1 * kR;
  const double vt = vn * std::tan(alpha_deg * kPi / 180.0);
  LoadedScene l = test::load(floor_scene(dt, kR + g0, vt, -vn, kMu, false));
  Scene& s = l.scene;
  setup_engines(s);
  const double tc = kPi * std::sqrt(disc_mass() / kKn);
  advance(s, static_cast<long long>(std::ceil((g0 / vn + 2.0 * tc) / dt)));
  EXPECT_GT(s.grains.y[0], kR) << "disc still on the wall at alpha " << alpha_deg;
  return {s.grains.vx[0], s.grains.vy[0], s.grains.omega[0]};
}

TEST(EngineOblique, GrossSlidingMatchesTheRigidBodyImpulseSolution) {
  const double vn = 0.1;  // m/s normal approach speed
  const double m = disc_mass(), inertia = 0.5 * m * kR * kR;
  const double tc = kPi * std::sqrt(m / kKn);
  const double dt = tc / 1000;
  const double dmax = vn * std::sqrt(m / kKn);  // peak overlap, 0.29 % of r
  for (double alpha : {40.0, 50.0, 60.0, 70.0, 80.0}) {  // tan(alpha) >= 0.84 > 6 mu = 0.6
    const double vt = vn * std::tan(alpha * kPi / 180.0);
    const Rebound r = oblique(alpha, vn, dt);
    const double omega_rigid = -4.0 * kMu * vn / kR;
    // The law applies the force at r - delta/2 from the centre (middle of the overlap), so the
    // torque arm is shorter than r by delta/2 on average over the impulse: for a half-sine force
    // the force-weighted mean overlap is pi dmax / 4, hence the factor (1 - pi dmax / (8 r)).
    const double omega_lever = omega_rigid * (1.0 - kPi * dmax / (8.0 * kR));
    std::printf("alpha %4.1f deg: vy'/vn %.9f, vt' %.9f (rigid %.9f), omega' %.6f (rigid %.6f, lever-corrected %.6f)\n",
                alpha, r.vy / vn, r.vx, vt - 2.0 * kMu * vn, r.omega, omega_rigid, omega_lever);
    // Normal restitution 1 to the leapfrog's (omega dt)^2 = 1e-5 accuracy.
    EXPECT_NEAR(r.vy / vn, 1.0, 1e-5);
    // While sliding, each step's friction force is exactly mu times its normal force, so the
    // tangential impulse is mu times the normal one to round-off (1e-12 relative, ~1000 steps of
    // sums), whatever the discretisation error of the normal impulse itself.
    EXPECT_NEAR(r.vx, vt - kMu * (vn + r.vy), 1e-12 * vt);
    // Against the rigid-body solution: the normal impulse is 2 m vn to 1e-5 (above), so the
    // tangential velocity error is at most mu vn * 1e-5 plus round-off.
    EXPECT_NEAR(r.vx, vt - 2.0 * kMu * vn, 2e-6 * kMu * vn);
    // Spin: within the lever-arm effect of the rigid-body value (at most dmax / (2 r) = 0.15 %),
    // and within 1e-4 of the lever-corrected value (the remaining terms are the O(dmax^2/r^2) arm
    // variation and the 1e-5 impulse error).
    EXPECT_NEAR(r.omega, omega_rigid, std::fabs(omega_rigid) * dmax / (2.0 * kR));
    EXPECT_NEAR(r.omega, omega_lever, std::fabs(omega_rigid) * 1e-4);
    (void)inertia;
  }
}

TEST(EngineOblique, StickingRegimeIsBoundedByCoulombAndEnergy) {
  const double vn = 0.1;
  const double m = disc_mass(), inertia = 0.5 * m * kR * kR;
  const double dt = kPi * std::sqrt(m / kKn) / 1000;
  for (double alpha : {2.0, 5.0, 10.0, 20.0, 30.0}) {  // tan(alpha) < 6 mu: the contact point sticks
    const double vt = vn * std::tan(alpha * kPi / 180.0);
    const Rebound r = oblique(alpha, vn, dt);
    const double pn = m * (r.vy + vn), pt = m * (r.vx - vt);  // impulses, N s/m
    const double slip_in = vt, slip_out = r.vx + r.omega * kR;  // contact-point tangential velocity
    const double ke_in = 0.5 * m * (vt * vt + vn * vn);
    const double ke_out = 0.5 * m * (r.vx * r.vx + r.vy * r.vy) + 0.5 * inertia * r.omega * r.omega;
    std::printf("alpha %4.1f deg: |Pt|/(mu Pn) %.6f, slip out/in %+.6f, KE out/in %.9f\n", alpha,
                std::fabs(pt) / (kMu * pn), slip_out / slip_in, ke_out / ke_in);
    EXPECT_LT(pt, 0.0) << "friction opposes the tangential motion";
    EXPECT_LE(std::fabs(pt), kMu * pn * (1.0 + 1e-12)) << "Coulomb bound on the impulse";
    // No damping, so the only losses are Coulomb slip; the leapfrog's energy error over a contact
    // is O((omega dt)^2) = 1e-5 relative: the rebound may not gain more than that.
    EXPECT_LE(ke_out, ke_in * (1.0 + 1e-5));
    // The slip can reverse (tangential compliance) but not grow: |slip out| <= |slip in|, up to
    // the same energy tolerance (slip energy is m/3 slip^2 / 2 of the total).
    EXPECT_LE(std::fabs(slip_out), std::fabs(slip_in) * (1.0 + 1e-4));
  }
}

TEST(EngineOblique, SlideToRollEndsAtTwoThirdsOfTheInitialSpeed) {
  const double v0 = 1.0, mu = 0.3, g = 9.81;
  const double m = disc_mass();
  const double delta0 = m * g / kKn;  // static overlap: the disc starts in equilibrium (no bounce)
  const double dt = 1e-5;             // omega_n dt = 0.035, omega_t dt = 0.06
  LoadedScene l = test::load(floor_scene(dt, kR - delta0, v0, 0.0, mu, true));
  Scene& s = l.scene;
  setup_engines(s);
  const double t_slide = v0 / (3.0 * mu * g);  // rigid body: slip v0 - 3 mu g t reaches 0
  double t_roll = -1.0;
  const long long n_roll = static_cast<long long>(std::ceil(2.0 * t_slide / dt));
  for (long long i = 0; i < n_roll; ++i) {
    advance(s, 1);
    if (t_roll < 0.0 && s.grains.vx[0] + s.grains.omega[0] * kR <= 0.0) t_roll = s.time;
  }
  // Once rolling, the tangential spring rings at omega_t = sqrt(3 ks / m) = 6000 rad/s with
  // amplitude ~ mu g / omega_t = 5e-4 m/s; averaging over 0.05 s (~50 periods) leaves < 1e-5.
  const long long n_avg = static_cast<long long>(0.05 / dt);
  double sum_v = 0.0, sum_slip = 0.0;
  for (long long i = 0; i < n_avg; ++i) {
    advance(s, 1);
    sum_v += s.grains.vx[0];
    sum_slip += s.grains.vx[0] + s.grains.omega[0] * kR;
  }
  const double v_final = sum_v / n_avg;
  std::printf("slide-to-roll: v_final/v0 %.9f (2/3 = %.9f), rolling at t %.6f s (rigid %.6f s), mean slip %.2e m/s\n",
              v_final / v0, 2.0 / 3.0, t_roll, t_slide, sum_slip / n_avg);
  // Exact for the rigid disc is 2/3; the law's lever r - delta0/2 changes it by delta0/r ~ 1e-4
  // (delta0 = 8e-7 m, r = 1 cm: 8e-5), and the averaging residual is < 1e-5: tolerance 2e-4.
  EXPECT_NEAR(v_final / v0, 2.0 / 3.0, 2e-4);
  EXPECT_NEAR(sum_slip / n_avg, 0.0, 1e-4 * v0) << "the disc rolls without slipping";
  // Rolling begins at v0 / (3 mu g) to within the tangential spring's response time (~1/omega_t =
  // 1.7e-4 s, 0.15 % of t_slide) plus one step: tolerance 0.5 %.
  EXPECT_NEAR(t_roll, t_slide, 5e-3 * t_slide);
}

}  // namespace
}  // namespace clump2d
