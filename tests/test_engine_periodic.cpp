// Energy balance in a deforming periodic cell: a packed 4x4 lattice of elastic discs (mu = 0, no
// damping) in a periodic cell driven by a mean velocity gradient L (compression + shear). The only
// energy input is the cell's work, -(sum f (x) l) : L dt, booked as boundary_work by the
// integrator, so initial + boundary_work = kinetic + elastic must hold, converging with dt.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "engine_test_util.hpp"

namespace clump2d {
namespace {

using test::num;

struct PeriodicRun {
  double ledger;    // max |in - out| / max(in, out) over the run, with boundary_work as booked
  double trapezoid; // the same with a further shift of half a step's work (no longer the rule booked)
  double boundary;  // boundary work at the end, J/m
  double elastic0, elastic1;
};

PeriodicRun periodic_run(double dt) {
  const double r = 0.012, a = 0.0235;  // spacing below 2r: every neighbour pair starts overlapping
  std::string toml = "[scene]\ndensity = 1000\ndt = " + num(dt) +
                     "\nsteps = 1\nallow_initial_overlap = true\n[cell]\nperiodic = true\nsize = [" + num(4 * a) +
                     ", " + num(4 * a) + "]\n";
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      toml += "[[grain]]\nelements = [[" + num((i + 0.5) * a) + ", " + num((j + 0.5) * a) + ", " + num(r) +
              "]]\nvelocity = [" + num(0.01 * std::sin(1.0 + 3 * i + 7 * j)) + ", " +
              num(0.01 * std::cos(2.0 + 5 * i + j)) + "]\n";
  toml +=
      "[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = 1e6\nks = 1e6\nmu = 0.0\n"
      "[[engine]]\ntype = \"leapfrog\"\n";
  LoadedScene l = test::load(toml);
  Scene& s = l.scene;
  s.cell.velocity_gradient = {-0.5, 0.3, 0.1, -0.2};  // 1/s: compression with shear
  setup_engines(s);
  PeriodicRun out{0.0, 0.0, 0.0, 0.0, 0.0};
  const long long steps = std::llround(0.02 / dt);  // 1 % strain
  double first = 0.0, previous = 0.0;
  for (long long i = 0; i < steps; ++i) {
    advance(s, 1);
    const EnergyLedger& g = s.energy;
    const double increment = g.boundary_work - previous;  // -V_n : L dt, booked for [t_n, t_n+1]
    previous = g.boundary_work;
    if (i == 0) {
      out.elastic0 = s.elastic_energy;
      first = increment;
    }
    const double e_out = s.kinetic_centred + s.elastic_energy + g.friction_dissipation;
    const double in = g.initial + g.boundary_work;
    out.ledger = std::max(out.ledger, std::fabs(in - e_out) / std::max(std::fabs(in), std::fabs(e_out)));
    // Shifted by half the first and half the last increment (what turned the old one-step-ahead
    // booking into the trapezoid rule; printed only, for comparison).
    const double in_t = in - 0.5 * first - 0.5 * increment;
    out.trapezoid = std::max(out.trapezoid, std::fabs(in_t - e_out) / std::max(std::fabs(in_t), std::fabs(e_out)));
  }
  out.boundary = s.energy.boundary_work;
  out.elastic1 = s.elastic_energy;
  return out;
}

TEST(EnginePeriodic, CellWorkBalancesKineticAndElasticEnergy) {
  const PeriodicRun a = periodic_run(1e-5), b = periodic_run(5e-6);
  std::printf("periodic: elastic %.4e -> %.4e J/m, boundary work %.4e J/m; ledger error dt 1e-5 %.3e, dt 5e-6 %.3e; "
              "trapezoid %.3e, %.3e\n", a.elastic0, a.elastic1, a.boundary, a.ledger, b.ledger, a.trapezoid, b.trapezoid);
  // Compressing a loaded packing does work on it (the frictionless square lattice has no shear
  // stiffness, so the perturbed lattice collapses and part of its elastic energy turns kinetic).
  EXPECT_GT(a.boundary, 0.0);
  // The integrator books the cell's work by the trapezoid rule through t_n (plugin/leapfrog.cpp;
  // it booked -V_n : L dt one step ahead before, a first-order offset of one step's work, 1.6e-4
  // here): the balance is second order, ratio ~4 per halving (> 3 required; measured 3.6e-5 at
  // dt = 1e-5 s while the lattice collapses, bar 1e-4).
  EXPECT_LT(a.ledger, 1e-4);
  EXPECT_GT(a.ledger / b.ledger, 3.0);
}

}  // namespace
}  // namespace clump2d
