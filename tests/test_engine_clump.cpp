// Verification, clumps (issue items 5-7):
//   5. Scene::add_grain puts the body frame at the exact disc-union centroid, mass = rho * area,
//      inertia = rho * J (J about the centroid), checked against an independent grid quadrature;
//   6. a free spinning clump (no contacts): momenta and energy conserved to round-off, elements
//      rotate rigidly about the centroid, overlapping elements of one clump never interact;
//   7. clump-clump and clump-wall collisions without damping or friction: energy conserved to
//      O(dt^2) (two dt shown), linear and angular momentum to round-off in free space.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine_test_util.hpp"
#include "geometry/disc_union.hpp"

namespace clump2d {
namespace {

using test::num;

constexpr double kPi = 3.14159265358979323846;

TEST(EngineClump, AddGrainPutsTheBodyFrameAtTheUnionCentroid) {
  const std::vector<Circle> trimer = {{0.0, 0.0, 1.0}, {1.0, 0.0, 1.0}, {0.5, 0.8, 1.0}};
  const double rho = 2000.0;
  Scene s;
  const int g = s.add_grain(trimer, rho);
  ASSERT_EQ(g, 0);
  const double area = 6.312487838856;  // m^2, the reference value (12 digits)
  EXPECT_NEAR(s.grains.area[0], area, 1e-11 * area);
  EXPECT_DOUBLE_EQ(s.grains.mass[0], rho * s.grains.area[0]);
  EXPECT_DOUBLE_EQ(s.grains.inv_mass[0] * s.grains.mass[0], 1.0);
  EXPECT_DOUBLE_EQ(s.grains.inv_inertia[0] * s.grains.inertia[0], 1.0);
  EXPECT_NEAR(s.grains.x[0], 0.5, 1e-14) << "mirror symmetry about x = 0.5";

  // Independent midpoint-grid quadrature of area, centroid and the polar moment about that
  // centroid (h = 1.25e-3 m: boundary cells give ~1e-6 relative error on these smooth moments).
  const double h = 1.25e-3;
  double a = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0;
  for (double y = -1.0 + 0.5 * h; y < 1.8; y += h)
    for (double x = -1.0 + 0.5 * h; x < 2.0; x += h) {
      bool inside = false;
      for (const Circle& c : trimer) inside = inside || (x - c.x) * (x - c.x) + (y - c.y) * (y - c.y) < c.r * c.r;
      if (!inside) continue;
      a += h * h;
      sx += x * h * h;
      sy += y * h * h;
      sxx += (x * x + y * y) * h * h;
    }
  const double cx = sx / a, cy = sy / a, j_grid = sxx - a * (cx * cx + cy * cy);
  std::printf("grid: area %.9f, centroid (%.9f, %.9f), J %.9f; scene: area %.12f, centroid (%.12f, %.12f), J %.12f\n", a,
              cx, cy, j_grid, s.grains.area[0], s.grains.x[0], s.grains.y[0], s.grains.inertia[0] / rho);
  EXPECT_NEAR(s.grains.area[0], a, 1e-4 * a);
  EXPECT_NEAR(s.grains.x[0], cx, 1e-4);
  EXPECT_NEAR(s.grains.y[0], cy, 1e-4);
  // About the centroid, not about the origin or the first element: those differ by A |c|^2 ~ 0.9 J.
  EXPECT_NEAR(s.grains.inertia[0], rho * j_grid, 1e-4 * rho * j_grid);

  // The body frame: offsets are the world centres minus the centroid, and the world positions the
  // scene derives at angle 0 are the given centres.
  for (int e = 0; e < 3; ++e) {
    EXPECT_NEAR(s.elements.ox[e] + s.grains.x[0], trimer[e].x, 1e-15);
    EXPECT_NEAR(s.elements.oy[e] + s.grains.y[0], trimer[e].y, 1e-15);
    EXPECT_NEAR(s.elements.wx[e], trimer[e].x, 1e-15);
    EXPECT_NEAR(s.elements.wy[e], trimer[e].y, 1e-15);
  }
  // First moment of the union about the body origin vanishes (that is what "at the centroid"
  // means), checked on the grid with offsets: sum over cells of (p - c) ~ 0.
  EXPECT_NEAR(sx - a * s.grains.x[0], 0.0, 1e-4 * a);
  EXPECT_NEAR(sy - a * s.grains.y[0], 0.0, 1e-4 * a);
}

TEST(EngineClump, SceneAngleRotatesTheElementsAboutTheCentroid) {
  // The same trimer read from a scene with angle = pi/2: centroid unchanged, offsets turned.
  const std::string toml =
      "[scene]\ndensity = 2000\ndt = 1e-4\nsteps = 1\n"
      "[[grain]]\nelements = [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.5, 0.8, 1.0]]\nangle = " +
      num(0.5 * kPi) + "\n[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(toml);
  const Scene& s = l.scene;
  const UnionProperties u = disc_union_properties({{0.0, 0.0, 1.0}, {1.0, 0.0, 1.0}, {0.5, 0.8, 1.0}});
  EXPECT_DOUBLE_EQ(s.grains.x[0], u.centroid_x);
  EXPECT_DOUBLE_EQ(s.grains.y[0], u.centroid_y);
  for (int e = 0; e < 3; ++e) {
    // R(pi/2) (ox, oy) = (-oy, ox)
    EXPECT_NEAR(s.elements.wx[e] - s.grains.x[0], -s.elements.oy[e], 1e-15);
    EXPECT_NEAR(s.elements.wy[e] - s.grains.y[0], s.elements.ox[e], 1e-15);
  }
}

TEST(EngineClump, FreeSpinningClumpConservesEverythingAndRotatesRigidly) {
  // A trimer of 1 cm discs, moving and spinning in free space, with the collider and the contact
  // law listed: its own (overlapping) elements must never interact.
  const double r = 0.01, v[2] = {0.3, -0.2}, omega = 50.0, dt = 1e-5;
  const long long steps = 100000;
  const std::string toml = "[scene]\ndensity = 2650\ndt = " + num(dt) +
                           "\nsteps = 1\n[[grain]]\nelements = [[0.0, 0.0, " + num(r) + "], [" + num(r) + ", 0.0, " +
                           num(r) + "], [" + num(0.5 * r) + ", " + num(0.8 * r) + ", " + num(r) + "]]\nvelocity = [" +
                           num(v[0]) + ", " + num(v[1]) + "]\nspin = " + num(omega) +
                           "\n[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\n"
                           "kn = 1e7\nks = 1e7\nmu = 0.5\n[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  setup_engines(s);
  const double x0 = s.grains.x[0], y0 = s.grains.y[0];
  double px0, py0, l0, ps, ls;
  test::momenta(s, px0, py0, l0, ps, ls);
  const double ke0 = s.kinetic_energy();
  std::vector<double> d0;  // element-element distances
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b)
      d0.push_back(std::hypot(s.elements.wx[b] - s.elements.wx[a], s.elements.wy[b] - s.elements.wy[a]));
  double max_force = 0.0;
  for (long long i = 0; i < steps; ++i) {
    advance(s, 1);
    max_force = std::max({max_force, std::fabs(s.grains.fx[0]), std::fabs(s.grains.fy[0]), std::fabs(s.grains.torque[0])});
  }
  EXPECT_EQ(max_force, 0.0) << "elements of one clump interacted";
  EXPECT_TRUE(s.pairs.empty()) << "the collider listed a pair inside one clump";
  // No force: velocities and spin are untouched bit for bit, so momentum and energy are exact.
  EXPECT_EQ(s.grains.vx[0], v[0]);
  EXPECT_EQ(s.grains.vy[0], v[1]);
  EXPECT_EQ(s.grains.omega[0], omega);
  EXPECT_EQ(s.kinetic_energy(), ke0);
  double px, py, lz, ps1, ls1;
  test::momenta(s, px, py, lz, ps1, ls1);
  EXPECT_EQ(px, px0);
  EXPECT_EQ(py, py0);
  // Angular momentum about the origin changes only through the rounding of x += v dt: 1e5 steps
  // with one rounding of ~1e-16 |x| each, bounded by 1e5 * 2.2e-16 = 2.2e-11 relative.
  EXPECT_NEAR(lz, l0, 2.2e-11 * std::max(ls, ls1));
  // Positions: linear in time, angle omega t, to the same accumulated rounding.
  const double t = steps * dt;
  EXPECT_NEAR(s.grains.x[0], x0 + v[0] * t, 2.2e-11 * (std::fabs(x0) + std::fabs(v[0] * t)));
  EXPECT_NEAR(s.grains.y[0], y0 + v[1] * t, 2.2e-11 * (std::fabs(y0) + std::fabs(v[1] * t)));
  EXPECT_NEAR(s.grains.theta[0], omega * t, 2.2e-11 * omega * t);
  // Rigid rotation: each element at centroid + R(theta) offset, distances unchanged.
  const double c = std::cos(s.grains.theta[0]), sn = std::sin(s.grains.theta[0]);
  int k = 0;
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(s.elements.wx[a], s.grains.x[0] + c * s.elements.ox[a] - sn * s.elements.oy[a], 1e-15);
    EXPECT_NEAR(s.elements.wy[a], s.grains.y[0] + sn * s.elements.ox[a] + c * s.elements.oy[a], 1e-15);
    for (int b = a + 1; b < 3; ++b, ++k)
      EXPECT_NEAR(std::hypot(s.elements.wx[b] - s.elements.wx[a], s.elements.wy[b] - s.elements.wy[a]), d0[k],
                  1e-14 * d0[k]);
  }
}

// Several dimers and trimers (1 cm elements), with velocities, spins and orientations, either in a
// box of 4 walls or in free space (then aimed at each other). No damping, mu = 0.
std::string clump_scene(double dt, bool walls, const std::string& mu = "0.0", const std::string& extra = "") {
  const double r = 0.02;
  struct Placed {
    double x, y, angle, vx, vy, spin;
    bool trimer;
  };
  // Box [0, 0.4]^2; in free space the same clumps are shifted to the origin and aimed inwards.
  std::vector<Placed> p = {{0.10, 0.10, 0.3, 0.45, 0.20, 15.0, false},  {0.20, 0.10, 1.1, -0.30, 0.35, -20.0, true},
                           {0.30, 0.10, 2.0, -0.40, 0.25, 10.0, false}, {0.10, 0.25, 0.7, 0.35, -0.30, -12.0, true},
                           {0.20, 0.25, 2.6, 0.10, -0.45, 25.0, false}, {0.30, 0.28, 1.6, -0.25, -0.35, -8.0, true}};
  std::string t = "[scene]\ndensity = 1000\ndt = " + num(dt) + "\nsteps = 1\n";
  if (walls)
    t +=
        "[[wall]]\nname = \"left\"\npoint = [0.0, 0.0]\nnormal = [1.0, 0.0]\n"
        "[[wall]]\nname = \"right\"\npoint = [0.4, 0.0]\nnormal = [-1.0, 0.0]\n"
        "[[wall]]\nname = \"bottom\"\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n"
        "[[wall]]\nname = \"top\"\npoint = [0.0, 0.4]\nnormal = [0.0, -1.0]\n";
  for (const Placed& q : p) {
    double x = q.x, y = q.y, vx = q.vx, vy = q.vy;
    if (!walls) {  // centred on the origin, every clump aimed at the centre plus its own drift
      x -= 0.2;
      y -= 0.19;
      const double d = std::hypot(x, y);
      vx = -0.4 * x / d + 0.3 * q.vx;
      vy = -0.4 * y / d + 0.3 * q.vy;
    }
    const double c = std::cos(q.angle), s = std::sin(q.angle);
    auto el = [&](double ox, double oy) {
      return "[" + num(x + c * ox - s * oy) + ", " + num(y + s * ox + c * oy) + ", " + num(r) + "]";
    };
    t += "[[grain]]\nelements = [" +
         (q.trimer ? el(-0.5 * r, -0.4 * r) + ", " + el(0.5 * r, -0.4 * r) + ", " + el(0.0, 0.4 * r)
                   : el(-0.6 * r, 0.0) + ", " + el(0.6 * r, 0.0)) +
         "]\nvelocity = [" + num(vx) + ", " + num(vy) + "]\nspin = " + num(q.spin) + "\n";
  }
  t +=
      "[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = 1e6\nks = 1e6\nmu = " + mu +
      "\n" + extra + "[[engine]]\ntype = \"leapfrog\"\n";
  return t;
}

struct EnergyRun {
  double max_rel_error;  // max over steps |E_n - E_0| / E_0, E = time-centred kinetic + elastic
  double max_ledger;     // max |initial + work in - stored - dissipated| / E_0 from the engine's ledger
  long long wall_contacts, pair_contacts;  // contact-steps seen (the run must actually collide)
  double friction;       // friction dissipation reported (mu = 0: must be exactly 0)
};

EnergyRun energy_run(double dt, double duration, bool walls) {
  LoadedScene l = test::load(clump_scene(dt, walls));
  Scene& s = l.scene;
  setup_engines(s);
  const long long steps = static_cast<long long>(std::llround(duration / dt));
  EnergyRun out{0.0, 0.0, 0, 0, 0.0};
  double e0 = 0.0;
  for (long long i = 0; i < steps; ++i) {
    const test::Velocities before = test::velocities(s);
    advance(s, 1);
    const double e = test::kinetic_centred(s, before) + s.elastic_energy;
    if (i == 0) e0 = e;
    out.max_rel_error = std::max(out.max_rel_error, std::fabs(e - e0) / e0);
    const EnergyLedger& g = s.energy;
    const double ledger = g.initial + g.boundary_work + g.gravity_work -
                          (e + g.friction_dissipation + g.viscous_dissipation + g.local_damping_dissipation +
                           g.dashpot_dissipation);
    out.max_ledger = std::max(out.max_ledger, std::fabs(ledger) / e0);
    for (const WallPair& p : s.wall_pairs) out.wall_contacts += p.touching;
    for (const ElementPair& p : s.pairs) out.pair_contacts += p.touching;
  }
  out.friction = s.energy.friction_dissipation;
  return out;
}

TEST(EngineClump, ElasticClumpCollisionsInABoxConserveEnergyAtSecondOrder) {
  // kn = 1e6 N/m^2, clump masses ~2 kg/m: contact frequencies up to ~2000 rad/s with rotation;
  // dt = 1e-5 s gives omega dt <= 0.02 and 1e5 steps = 1 s, several wall and clump impacts each.
  const double duration = 1.0;
  const EnergyRun a = energy_run(1e-5, duration, true);
  const EnergyRun b = energy_run(5e-6, duration, true);
  std::printf("box: dt 1e-5: max |dE|/E0 %.3e (ledger %.3e), dt 5e-6: %.3e (ledger %.3e); contact-steps wall %lld pair %lld\n",
              a.max_rel_error, a.max_ledger, b.max_rel_error, b.max_ledger, a.wall_contacts, a.pair_contacts);
  EXPECT_GT(a.wall_contacts, 1000) << "the scene must hit the walls";
  EXPECT_GT(a.pair_contacts, 1000) << "the clumps must collide with each other";
  // The bar: below 1e-3 over 1e5 steps.
  EXPECT_LT(a.max_rel_error, 1e-3);
  // Leapfrog is second order: halving dt must cut the worst error by ~4 (at least 2.5 here, the
  // contact-onset phases differ between the two runs).
  EXPECT_LT(b.max_rel_error, a.max_rel_error / 2.5);
  // With mu = 0 no tangential force acts, so nothing may be booked as friction.
  EXPECT_EQ(a.friction, 0.0);
  EXPECT_EQ(b.friction, 0.0);
}

TEST(EngineClump, FreeSpaceClumpCollisionsConserveMomentaToRoundOff) {
  const double dt = 1e-5;
  LoadedScene l = test::load(clump_scene(dt, false));
  Scene& s = l.scene;
  setup_engines(s);
  double px0, py0, l0, ps, ls;
  test::momenta(s, px0, py0, l0, ps, ls);
  long long contacts = 0;
  double worst_p = 0.0, worst_l = 0.0;
  const long long steps = 100000;
  for (long long i = 0; i < steps; ++i) {
    advance(s, 1);
    for (const ElementPair& p : s.pairs) contacts += p.touching;
    double px, py, lz, p1, l1;
    test::momenta(s, px, py, lz, p1, l1);
    worst_p = std::max(worst_p, std::hypot(px - px0, py - py0) / ps);
    worst_l = std::max(worst_l, std::fabs(lz - l0) / ls);
  }
  std::printf("free space: %lld contact-steps, max |dP|/sum m|v| %.3e, max |dL|/sum |L_i| %.3e\n", contacts, worst_p,
              worst_l);
  EXPECT_GT(contacts, 1000) << "the clumps must collide";
  // Pair forces are applied as +f and -f at one contact point, so momentum and angular momentum
  // about the origin change only by rounding: a few ulps of the largest term per step, bounded by
  // 1e5 steps * 4 * 2.2e-16 ~ 1e-10 relative to the sum of the magnitudes.
  EXPECT_LT(worst_p, 1e-10);
  EXPECT_LT(worst_l, 1e-10);
}

// The ledger with every term active: gravity, Coulomb slip, contact dashpots. Its balance
// initial + gravity_work (+ boundary_work = 0, walls at rest) = kinetic + elastic + dissipations
// is checked at two dt over 1 s of clumps falling, bouncing, sliding and settling.
double ledger_error(double dt) {
  LoadedScene l = test::load(clump_scene(dt, true, "0.3",
                                         "[[engine]]\ntype = \"contact_dashpot\"\nzeta_n = 0.1\nzeta_t = 0.1\n"
                                         "[[engine]]\ntype = \"gravity\"\nacceleration = [0.0, -9.81]\n"));
  Scene& s = l.scene;
  setup_engines(s);
  const long long steps = std::llround(1.0 / dt);
  double worst = 0.0;
  for (long long i = 0; i < steps; ++i) {
    advance(s, 1);
    const EnergyLedger& g = s.energy;
    const double in = g.initial + g.boundary_work + g.gravity_work;
    const double out = s.kinetic_centred + s.elastic_energy + g.friction_dissipation + g.dashpot_dissipation +
                       g.viscous_dissipation + g.local_damping_dissipation;
    worst = std::max(worst, std::fabs(in - out) / std::max(std::fabs(in), std::fabs(out)));
  }
  std::printf("ledger dt %.1e: friction %.4e J/m, dashpot %.4e J/m, gravity work %.4e J/m, worst |in-out|/max %.3e\n", dt,
              s.energy.friction_dissipation, s.energy.dashpot_dissipation, s.energy.gravity_work, worst);
  EXPECT_GT(s.energy.friction_dissipation, 0.0);
  EXPECT_GT(s.energy.dashpot_dissipation, 0.0);
  EXPECT_GT(s.energy.gravity_work, 0.0);
  return worst;
}

TEST(EngineClump, EnergyLedgerBalancesWithGravityFrictionAndDashpots) {
  const double a = ledger_error(1e-5), b = ledger_error(5e-6);
  // The dashpots and Coulomb slip book their dissipation with v(n-1/2), half a step before the
  // time-centred kinetic energy, so where they act the ledger is FIRST order in dt (the
  // conservative part is second order: 8e-6 at dt = 1e-5 s in the test above). Check that order
  // (error ratio 2 +- 0.3 per halving of dt) and a bar of omega dt / 10 = 2e-3 at dt = 1e-5 s
  // (omega ~ 2000 rad/s), the size of a half-step lag on a dissipation that is 70 % of the energy.
  std::printf("ledger error ratio dt / (dt/2): %.3f\n", a / b);
  EXPECT_LT(a, 2e-3);
  EXPECT_NEAR(a / b, 2.0, 0.3);
}

}  // namespace
}  // namespace clump2d
