// Verification, normal impacts (2-D analogues of Chung & Ooi 2011, tests 1 and 2):
//   1. two equal discs, linear spring, no damping: contact duration pi sqrt(m*/kn), peak overlap
//      v sqrt(m*/kn), restitution 1, with the convergence in dt shown;
//   2. a disc on a wall with a contact dashpot of damping ratio zeta: restitution
//      exp(-pi zeta / sqrt(1 - zeta^2)) (no_tension = false), and above it with no_tension = true.
// Scenes go through the TOML reader, so these are the engines a scene file lists.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "engine_test_util.hpp"

namespace clump2d {
namespace {

using test::num;

constexpr double kPi = 3.14159265358979323846;
constexpr double kR = 0.01;      // disc radius, m
constexpr double kRho = 2650.0;  // kg/m^3
constexpr double kKn = 1e6;      // N/m^2 (per m of thickness)

double disc_mass() { return kRho * kPi * kR * kR; }  // kg/m

struct PairImpact {
  double duration, peak_overlap, restitution;
};

// Two discs approach along x with relative speed v from a gap g0; the run goes well past the
// separation, then the free-flight lines before and after the contact give the contact's start
// and end times exactly (positions are linear in time out of contact, so no sampling error).
PairImpact two_disc_impact(double v, double dt) {
  const double g0 = 0.1 * kR;  // inside the collider's skin (0.3 r): the pair is listed from step 0
  std::string toml = "[scene]\ndensity = " + num(kRho) + "\ndt = " + num(dt) + "\nsteps = 100000000\n" +
                     "[[grain]]\nelements = [[" + num(-(kR + 0.5 * g0)) + ", 0.0, " + num(kR) + "]]\nvelocity = [" +
                     num(0.5 * v) + ", 0.0]\n" + "[[grain]]\nelements = [[" + num(kR + 0.5 * g0) + ", 0.0, " +
                     num(kR) + "]]\nvelocity = [" + num(-0.5 * v) + ", 0.0]\n" +
                     "[[engine]]\ntype = \"verlet_collider\"\n" + "[[engine]]\ntype = \"linear_spring\"\nkn = " +
                     num(kKn) + "\nks = " + num(kKn) + "\nmu = 0.0\n" + "[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  setup_engines(s);
  const double m_star = 0.5 * disc_mass();
  const double tc = kPi * std::sqrt(m_star / kKn);
  const double t0 = g0 / v;  // contact starts when the incoming free-flight lines close the gap
  const long long steps = static_cast<long long>(std::ceil((t0 + 2.0 * tc) / dt));
  double peak = 0.0;
  for (long long i = 0; i < steps; ++i) {
    advance(s, 1);
    peak = std::max(peak, 2.0 * kR - (s.grains.x[1] - s.grains.x[0]));
  }
  const double v_out = s.grains.vx[1] - s.grains.vx[0];  // separation speed (free flight now)
  const double gap = s.grains.x[1] - s.grains.x[0] - 2.0 * kR;
  const double t_end = s.time - gap / v_out;
  return {t_end - t0, peak, v_out / v};
}

TEST(EngineImpact, TwoEqualDiscsMatchTheLinearOscillatorAndConverge) {
  const double v = 0.1;  // m/s relative approach speed: peak overlap 0.65 % of r
  const double m_star = 0.5 * disc_mass();
  const double tc = kPi * std::sqrt(m_star / kKn);
  const double dmax = v * std::sqrt(m_star / kKn);
  // Leapfrog's phase error for a linear oscillator is (omega dt)^2 / 24 relative, and the force
  // switching on and off between steps adds errors of the same order: every measure converges at
  // second order in dt. N steps per contact (omega dt = pi / N); at N = 1600 every relative error
  // must be below 1e-6 (the bar).
  const std::vector<int> per_contact = {100, 200, 400, 800, 1600};
  std::vector<double> e_t, e_d, e_e;
  for (int n : per_contact) {
    const PairImpact r = two_disc_impact(v, tc / n);
    e_t.push_back(std::fabs(r.duration / tc - 1.0));
    e_d.push_back(std::fabs(r.peak_overlap / dmax - 1.0));
    e_e.push_back(std::fabs(r.restitution - 1.0));
    std::printf("two discs, %4d steps/contact: duration err %.3e, peak overlap err %.3e, restitution err %.3e\n", n,
                e_t.back(), e_d.back(), e_e.back());
  }
  for (std::size_t i = 0; i < per_contact.size(); ++i) {
    const double h2 = (kPi / per_contact[i]) * (kPi / per_contact[i]);  // (omega dt)^2
    // Duration: measured from the exact free-flight lines, so only the integrator's error is
    // left, and it is leapfrog's known frequency error: the discrete oscillator has
    // cos(omega_h dt) = 1 - (omega dt)^2 / 2, i.e. omega_h = omega (1 + (omega dt)^2 / 24 + ...),
    // so the contact is shorter by (omega dt)^2 / 24 relative. Within 1 % of that constant (the
    // next term is (omega dt)^2 / 640 relative to it, < 1e-4 here): second order, right constant.
    if (i > 0) {
      EXPECT_GT(e_t[i - 1], 3.5 * e_t[i]) << "duration, N=" << per_contact[i];
    }
    EXPECT_NEAR(e_t[i] / (h2 / 24.0), 1.0, 0.01) << "duration, N=" << per_contact[i];
    // Peak overlap: the largest sample of a cosine peak is at most dt/2 from it, (omega dt)^2 / 8
    // low, plus the integrator's (omega dt)^2 / 24: a second-order envelope (omega dt)^2 / 6 that
    // depends on where the samples fall, so the error is bounded by it rather than monotone.
    EXPECT_LT(e_d[i], h2 / 6.0) << "peak overlap, N=" << per_contact[i];
    // Restitution: leapfrog is symplectic, the exit speed error is a small fraction of the phase
    // error scale (measured ~1e-3 (omega dt)^2): bounded by (omega dt)^2 / 24 as well.
    EXPECT_LT(e_e[i], h2 / 24.0) << "restitution, N=" << per_contact[i];
  }
  EXPECT_LT(e_t.back(), 1e-6);
  EXPECT_LT(e_d.back(), 1e-6);
  EXPECT_LT(e_e.back(), 1e-6);
}

// A disc dropped onto a floor (wall at y = 0) with speed v; returns the rebound speed ratio.
double wall_restitution(double zeta, bool no_tension, double dt) {
  const double v = 0.1, g0 = 0.1 * kR;
  std::string toml = "[scene]\ndensity = " + num(kRho) + "\ndt = " + num(dt) + "\nsteps = 100000000\n" +
                     "[[wall]]\nname = \"bottom\"\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n" +
                     "[[grain]]\nelements = [[0.0, " + num(kR + g0) + ", " + num(kR) + "]]\nvelocity = [0.0, " +
                     num(-v) + "]\n" + "[[engine]]\ntype = \"verlet_collider\"\n" +
                     "[[engine]]\ntype = \"linear_spring\"\nkn = " + num(kKn) + "\nks = " + num(kKn) +
                     "\nmu = 0.0\n" + "[[engine]]\ntype = \"contact_dashpot\"\nzeta_n = " + num(zeta) +
                     "\nzeta_t = 0.0\nno_tension = " + (no_tension ? "true" : "false") + "\n" +
                     "[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  setup_engines(s);
  const double m = disc_mass();
  const double tc = kPi * std::sqrt(m / kKn) / std::sqrt(1.0 - zeta * zeta);
  const long long steps = static_cast<long long>(std::ceil((g0 / v + 2.0 * tc) / dt));
  advance(s, steps);
  EXPECT_GT(s.grains.y[0], kR) << "the disc must have left the wall";
  return s.grains.vy[0] / v;
}

TEST(EngineImpact, DashpotRestitutionMatchesTheDampedOscillator) {
  const double m = disc_mass();
  for (double zeta : {0.05, 0.2, 0.5}) {
    const double exact = std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta));
    const double tc = kPi * std::sqrt(m / kKn) / std::sqrt(1.0 - zeta * zeta);
    // The dashpot reads v(n-1/2), half a step behind the spring's x_n (as YADE's and LIGGGHTS'
    // dashpots do), so the restitution converges at FIRST order: error ~ zeta omega dt. We check
    // that order (ratio ~2 per halving) and that the Richardson extrapolation 2 e(dt/2) - e(dt),
    // which cancels the first-order term, lands on the analytic value: the remaining O(dt^2)
    // error at 1000-2000 steps per contact is below 1e-5 relative (tolerance 2e-5).
    std::vector<double> e;
    for (int n : {500, 1000, 2000}) e.push_back(wall_restitution(zeta, false, tc / n));
    const double err1 = std::fabs(e[1] / exact - 1.0), err2 = std::fabs(e[2] / exact - 1.0);
    const double rich = 2.0 * e[2] - e[1];
    std::printf("zeta %.2f: exact %.9f, e(500) %.9f, e(1000) %.9f, e(2000) %.9f, Richardson %.9f (rel err %.2e)\n", zeta,
                exact, e[0], e[1], e[2], rich, std::fabs(rich / exact - 1.0));
    EXPECT_LT(err2, err1);
    EXPECT_NEAR(err1 / err2, 2.0, 0.3) << "first-order convergence expected, zeta=" << zeta;
    EXPECT_LT(err2, 2.0 * zeta * std::sqrt(kKn / m) * tc / 2000) << "first-order bound zeta omega dt";
    EXPECT_NEAR(rich / exact, 1.0, 2e-5) << "zeta=" << zeta;

    // no_tension: the dashpot may not pull at the end of the rebound, so less energy is lost.
    const double e_nt = wall_restitution(zeta, true, tc / 2000);
    std::printf("zeta %.2f: no_tension restitution %.9f\n", zeta, e_nt);
    EXPECT_GT(e_nt, e[2] + 1e-6) << "zeta=" << zeta;
    EXPECT_LT(e_nt, 1.0) << "zeta=" << zeta;
  }
}

// A disc dropped on a second, fully blocked disc (blocked = "xyr": it cannot move, like a wall).
// The contact oscillator then has the free disc's mass, so the dashpot's critical damping must
// use m_eff = m, and the restitution is the wall's exp(-pi zeta / sqrt(1 - zeta^2)).
double blocked_target_restitution(double zeta, double dt) {
  const double v = 0.1, g0 = 0.1 * kR;
  std::string toml = "[scene]\ndensity = " + num(kRho) + "\ndt = " + num(dt) + "\nsteps = 100000000\n" +
                     "[[grain]]\nelements = [[0.0, 0.0, " + num(kR) + "]]\nblocked = \"xyr\"\n" +
                     "[[grain]]\nelements = [[0.0, " + num(2.0 * kR + g0) + ", " + num(kR) + "]]\nvelocity = [0.0, " +
                     num(-v) + "]\n" + "[[engine]]\ntype = \"verlet_collider\"\n" +
                     "[[engine]]\ntype = \"linear_spring\"\nkn = " + num(kKn) + "\nks = " + num(kKn) +
                     "\nmu = 0.0\n" + "[[engine]]\ntype = \"contact_dashpot\"\nzeta_n = " + num(zeta) +
                     "\nzeta_t = 0.0\nno_tension = false\n" + "[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  setup_engines(s);
  const double tc = kPi * std::sqrt(disc_mass() / kKn) / std::sqrt(1.0 - zeta * zeta);
  advance(s, static_cast<long long>(std::ceil((g0 / v + 2.0 * tc) / dt)));
  EXPECT_EQ(s.grains.y[0], 0.0) << "the blocked disc moved";
  return s.grains.vy[1] / v;
}

TEST(EngineImpact, DashpotAgainstABlockedGrainActsLikeAWall) {
  const double m = disc_mass();
  for (double zeta : {0.2, 0.5}) {
    const double exact = std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta));
    const double tc = kPi * std::sqrt(m / kKn) / std::sqrt(1.0 - zeta * zeta);
    const double e1 = blocked_target_restitution(zeta, tc / 1000), e2 = blocked_target_restitution(zeta, tc / 2000);
    const double rich = 2.0 * e2 - e1;  // first-order lag cancelled, as for the wall above
    std::printf("zeta %.2f on a blocked disc: e(1000) %.9f, e(2000) %.9f, Richardson %.9f, exact %.9f\n", zeta, e1, e2,
                rich, exact);
    EXPECT_NEAR(rich / exact, 1.0, 2e-5) << "zeta=" << zeta;
  }
}

}  // namespace
}  // namespace clump2d
