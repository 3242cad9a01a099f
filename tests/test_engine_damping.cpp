// Body-force effects on a single disc with no contacts, against their exact discrete and
// continuous solutions, with the energy ledger:
//   gravity          free fall: the ledger initial + gravity_work = kinetic (time-centred) holds to
//                    round-off (leapfrog is exact for constant force);
//   global_damping   v' = -alpha v: explicit in v(n-1/2), so v(n+1/2) = (1 - alpha dt)^(n+1) v0
//                    exactly, exp(-alpha t) to O(alpha^2 dt t);
//   local_damping    F -> F - lambda |F| sign(v): a falling disc accelerates at g (1 - lambda), a
//                    rising one decelerates at g (1 + lambda).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine_test_util.hpp"

namespace clump2d {
namespace {

using test::num;

std::string one_disc(double dt, double vx, double vy, double spin, const std::string& engines) {
  return "[scene]\ndensity = 2650\ndt = " + num(dt) + "\nsteps = 1\n[[grain]]\nelements = [[0.0, 0.0, 0.01]]\nvelocity = [" +
         num(vx) + ", " + num(vy) + "]\nspin = " + num(spin) + "\n" + engines + "[[engine]]\ntype = \"leapfrog\"\n";
}

TEST(EngineDamping, FreeFallLedgerIsExact) {
  const double dt = 1e-4, g = 9.81;
  LoadedScene l = test::load(one_disc(dt, 0.3, 2.0, 0.0, "[[engine]]\ntype = \"gravity\"\nacceleration = [0.0, -9.81]\n"));
  Scene& s = l.scene;
  setup_engines(s);
  double worst = 0.0;
  for (int i = 0; i < 10000; ++i) {
    advance(s, 1);
    const double balance = s.energy.initial + s.energy.gravity_work - s.kinetic_centred;
    worst = std::max(worst, std::fabs(balance) / s.energy.initial);
  }
  std::printf("free fall: max |initial + gravity_work - kinetic| / initial %.3e\n", worst);
  // Constant force: v(n+1/2) = v0 - g (n+1) dt exactly and the ledger identity is algebraic; only
  // rounding of 1e4 accumulated terms remains (1e4 * 2.2e-16 ~ 2e-12).
  EXPECT_LT(worst, 1e-11);
  EXPECT_NEAR(s.grains.vy[0], 2.0 - g * 10000 * dt, 1e-12);
}

TEST(EngineDamping, GlobalDampingDecaysExponentially) {
  const double dt = 1e-4, alpha = 5.0, v0x = 1.0, v0y = 0.5, w0 = 10.0;
  LoadedScene l = test::load(one_disc(dt, v0x, v0y, w0, "[[engine]]\ntype = \"global_damping\"\nalpha = 5.0\n"));
  Scene& s = l.scene;
  setup_engines(s);
  const double ke0 = s.kinetic_energy();
  const int n = 10000;  // t = 1 s, alpha t = 5
  advance(s, n);
  const double discrete = std::pow(1.0 - alpha * dt, n), continuous = std::exp(-alpha * n * dt);
  std::printf("global damping: v/v0 %.12e, (1 - alpha dt)^n %.12e, exp(-alpha t) %.12e; dissipated %.9e of %.9e\n",
              s.grains.vx[0] / v0x, discrete, continuous, s.energy.viscous_dissipation, ke0 - s.kinetic_centred);
  EXPECT_NEAR(s.grains.vx[0] / v0x, discrete, 1e-12 * discrete);
  EXPECT_NEAR(s.grains.vy[0] / v0y, discrete, 1e-12 * discrete);
  EXPECT_NEAR(s.grains.omega[0] / w0, discrete, 1e-12 * discrete);  // rotation damped by alpha too
  // (1 - a)^n / exp(-n a) = exp(-n a^2 / 2 + ...): relative 1.25e-3 here.
  EXPECT_NEAR(s.grains.vx[0] / v0x, continuous, 1.5e-3 * continuous);
  // The dissipation is booked with v(n-1/2) (the velocity the force used) while the time-centred
  // kinetic energy drops by alpha m v^2 dt (1 - 1.5 alpha dt) per step: first order, 1.5 alpha dt
  // = 7.5e-4 relative, bound 1e-3.
  const double dissipated = ke0 - s.kinetic_centred;
  EXPECT_NEAR(s.energy.viscous_dissipation, dissipated, 1e-3 * dissipated);
}

TEST(EngineDamping, LocalDampingScalesGravityByOneMinusOrPlusLambda) {
  const double dt = 1e-5, g = 9.81, lambda = 0.3, v0 = 1.0;
  LoadedScene l = test::load(one_disc(dt, 0.0, v0, 0.0,
                                      "[[engine]]\ntype = \"gravity\"\nacceleration = [0.0, -9.81]\n"
                                      "[[engine]]\ntype = \"local_damping\"\nlambda = 0.3\n"));
  Scene& s = l.scene;
  setup_engines(s);
  // Rising: deceleration g (1 + lambda) until the apex at t = v0 / (g (1 + lambda)).
  const double t_apex = v0 / (g * (1.0 + lambda));
  double t_turn = -1.0;
  const long long n = static_cast<long long>(3.0 * t_apex / dt);
  for (long long i = 0; i < n; ++i) {
    advance(s, 1);
    if (t_turn < 0.0 && s.grains.vy[0] < 0.0) t_turn = s.time;
  }
  // Falling since the apex at g (1 - lambda).
  const double t = s.time;
  const double v_expected = -g * (1.0 - lambda) * (t - t_apex);
  std::printf("local damping: apex at %.6f s (expected %.6f), v(t=%.4f) %.9f (expected %.9f)\n", t_turn, t_apex, t,
              s.grains.vy[0], v_expected);
  EXPECT_NEAR(t_turn, t_apex, 2.0 * dt);  // the sign change is seen within a step
  // The step that crosses v = 0 uses the rising rule for one step: error <= 2 lambda g dt.
  EXPECT_NEAR(s.grains.vy[0], v_expected, 2.0 * lambda * g * dt + 1e-12);
  // No motion, no force in x: the damping must not create any.
  EXPECT_EQ(s.grains.vx[0], 0.0);
}

// Blocked (prescribed) DOFs in the ledger: a grain blocked in x only still falls freely in y and
// its kinetic energy is that of y; a fully blocked grain moving at a prescribed velocity works on
// what it pushes like a wall.
TEST(EngineDamping, PartlyBlockedGrainFallsWithAnExactLedger) {
  const double dt = 1e-4, g = 9.81;
  std::string toml = one_disc(dt, 0.5, 1.0, 0.0, "[[engine]]\ntype = \"gravity\"\nacceleration = [0.0, -9.81]\n");
  toml.replace(toml.find("spin = "), 0, "blocked = \"x\"\n");
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  setup_engines(s);
  double worst = 0.0;
  for (int i = 0; i < 5000; ++i) {
    advance(s, 1);
    worst = std::max(worst, std::fabs(s.energy.initial + s.energy.gravity_work - s.kinetic_centred) / s.energy.initial);
  }
  const double m = s.grains.mass[0];
  std::printf("x-blocked fall: ledger %.3e, kinetic %.9e (1/2 m vy^2 = %.9e)\n", worst, s.kinetic_energy(),
              0.5 * m * s.grains.vy[0] * s.grains.vy[0]);
  EXPECT_EQ(s.grains.vx[0], 0.5) << "the prescribed velocity is kept";
  EXPECT_NEAR(s.grains.x[0], 0.5 * 5000 * dt, 1e-12);
  EXPECT_NEAR(s.grains.vy[0], 1.0 - g * 5000 * dt, 1e-12);
  EXPECT_DOUBLE_EQ(s.kinetic_energy(), 0.5 * m * s.grains.vy[0] * s.grains.vy[0]);
  EXPECT_LT(worst, 1e-11);  // algebraic identity for a constant force, rounding only
}

TEST(EngineDamping, DrivenGrainWorksLikeAMovingWall) {
  // A blocked disc driven at vd hits a free disc at rest (no friction, no damping): the free disc
  // leaves at 2 vd (elastic reflection off an infinite mass), and the driver's work, booked as
  // boundary work, equals the kinetic energy it gave, 2 m vd^2.
  const double r = 0.01, vd = 0.05, kn = 1e6, rho = 2650.0;
  const double m = rho * 3.14159265358979323846 * r * r;
  const double tc = 3.14159265358979323846 * std::sqrt(m / kn), dt = tc / 2000, g0 = 0.1 * r;
  const std::string toml = "[scene]\ndensity = " + num(rho) + "\ndt = " + num(dt) +
                           "\nsteps = 1\n[[grain]]\nelements = [[0.0, 0.0, " + num(r) +
                           "]]\nblocked = \"xyr\"\nvelocity = [" + num(vd) + ", 0.0]\n[[grain]]\nelements = [[" +
                           num(2 * r + g0) + ", 0.0, " + num(r) + "]]\n" +
                           "[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = " +
                           num(kn) + "\nks = " + num(kn) + "\nmu = 0.0\n[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  setup_engines(s);
  advance(s, static_cast<long long>(std::ceil((g0 / vd + 3.0 * tc) / dt)));
  const double ke = s.kinetic_centred;
  std::printf("driven disc: v_free/vd %.9f, boundary work %.9e, kinetic %.9e (2 m vd^2 = %.9e)\n", s.grains.vx[1] / vd,
              s.energy.boundary_work, ke, 2.0 * m * vd * vd);
  EXPECT_EQ(s.elastic_energy, 0.0) << "separated";
  EXPECT_NEAR(s.grains.vx[1] / vd, 2.0, 1e-6);  // (omega dt)^2 = 2.5e-6 scale, see test_engine_impact
  // After the contact the booked work is vd times the impulse m (v_free - 0) exactly, so the
  // balance is v_free vd = v_free^2 / 2: holds to the restitution error.
  EXPECT_NEAR(s.energy.boundary_work, ke, 1e-6 * ke);
  EXPECT_NEAR(s.energy.initial, 0.0, 1e-300) << "the driven grain's motion is not the system's energy";
}

}  // namespace
}  // namespace clump2d
