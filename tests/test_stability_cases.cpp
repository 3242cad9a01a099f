// Hard cases (label stability): small periodic biaxial tests of awkward assemblies and parameters,
// each a few seconds. A case is built as [[grain]] entries on a loose lattice (random orientations
// from a fixed sequence), read by the real scene reader, and driven through the cell's velocity
// gradient by a servo in this file (the periodic cell, no protocol engine):
//   compaction: L_ii = -r_c * clamp(2 (sigma0 - s_ii) / sigma0, -1, 1) until both stresses are within
//               5 % of sigma0 (or a step cap);
//   shear:      L_yy = -rate (axial, constant), L_xx = -4 rate * clamp(2 (sigma0 - s_xx) / sigma0, -1, 1)
//               (lateral stress held near sigma0; dilatancy needs more than `rate` of lateral
//               extension) until eps_yy reaches the case's strain.
// rate is set from the inertial number I = rate * d_mean * sqrt(rho / sigma0). dt is fixed (a
// critical_timestep engine at setup, assumed contacts), so the ledger sees no dt change. Safety
// 0.25: the largest ledger error is at the first contacts of the compaction (energy ~2e-5 of the
// final), where a contact detected only once it overlaps by up to its approach speed x dt gains
// or loses O(v dt / overlap) of its energy -- leapfrog's own first-order onset error, which the
// ledger reports truthfully: measured 1.0e-2, 5.4e-3, 2.7e-3 at safety 0.5, 0.25, 0.125 (mu = 0).
// Checked on every step block:
//   - everything finite (positions, velocities, energy);
//   - max overlap (per contact, relative to the smaller of the two radii) below the case's bound;
//     the overlap in metres over the assembly's smallest element radius is printed too (sampled
//     every block): it differs only where element sizes differ (big-big contacts vs r_min);
//   - the energy ledger: (initial + boundary work - elastic - kinetic - dissipations) / scale within
//     1 % once the energy put in exceeds 1e-6 of its final value (the column's ratio is 0/0 before);
// and at the end, after a forced collider rebuild, every grain's reduced coordinates in [0, 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "core/observables.hpp"
#include "engine_test_util.hpp"
#include "geometry/disc_union.hpp"
#include "plugin/contact_kinematics.hpp"

namespace clump2d {
namespace {

using Shape = std::vector<Circle>;  // body-frame circles, m

// Grain shapes. R is the largest element radius of the grain.
Shape disc(double r) { return {{0.0, 0.0, r}}; }

Shape trimer(double r) {  // three elements 1.2 r apart (overlapping members)
  return {{-0.6 * r, -0.35 * r, r}, {0.6 * r, -0.35 * r, r}, {0.0, 0.69 * r, r}};
}

// Five elements of radius R whose centres are 0.1 R apart (heavily overlapping), with six tiny
// elements (0.05 R, r_min / r_max = 0.05) on the outline, protruding by half their radius.
Shape tiny_and_overlapping(double R) {
  Shape s;
  for (int i = 0; i < 5; ++i) s.push_back({(i - 2) * 0.1 * R, 0.0, R});
  for (int k = 0; k < 6; ++k) {
    const double a = 2.0 * M_PI * k / 6.0 + 0.3;
    const double cx = (std::cos(a) > 0 ? 0.2 : -0.2) * R;  // centre of the end element on that side
    s.push_back({cx + R * std::cos(a), R * std::sin(a), 0.05 * R});
  }
  return s;
}

// 100 elements: a core of 0.85 R and 99 elements of 0.08 R on a ring of radius 0.92 R around it.
Shape hundred(double R) {
  Shape s = {{0.0, 0.0, 0.85 * R}};
  for (int k = 0; k < 99; ++k) {
    const double a = 2.0 * M_PI * k / 99.0;
    s.push_back({0.92 * R * std::cos(a), 0.92 * R * std::sin(a), 0.08 * R});
  }
  return s;
}

struct Case {
  std::string name;
  std::function<Shape(int site)> shape;  // shape of the grain at lattice site `site`
  int nx = 6, ny = 6;
  double mu = 0.5, ks_over_kn = 1.0, cohesion = 0.0;  // cohesion N/m, 0 = none
  double sigma0 = 1e6;                                // Pa
  double inertial = 1e-3;                             // I of the shear
  double strain = 0.1;                                // axial strain of the shear
  double overlap_bound = 0.05;                        // max overlap / smaller radius
};

struct Outcome {
  double max_overlap_rmin = 0.0;  // max overlap (m, sampled every block) / the smallest element radius
  double max_overlap = 0.0, max_energy_error = 0.0, final_energy_error = 0.0, eps_yy = 0.0, sxx = 0.0, syy = 0.0;
  long long steps = 0, worst_step = 0;
  double seconds = 0.0, worst_scale = 0.0;  // worst ledger row: step, energy scale / final scale
};

constexpr double kR = 0.01, kRho = 2650.0, kKn = 2.45e9;

std::string scene_text(const Case& c, double& d_mean) {
  std::ostringstream o;
  o.precision(17);
  // Lattice pitch from the largest bounding radius, so no two grains overlap at the start.
  std::vector<Shape> shapes;
  double bound = 0.0, dsum = 0.0;
  for (int i = 0; i < c.nx * c.ny; ++i) {
    shapes.push_back(c.shape(i));
    double b = 0.0;
    for (const Circle& e : shapes.back()) b = std::max(b, std::hypot(e.x, e.y) + e.r);
    bound = std::max(bound, b);
    dsum += 2.0 * b;
  }
  d_mean = dsum / (c.nx * c.ny);
  const double pitch = 2.05 * bound;
  o << "[scene]\nname = \"" << c.name << "\"\ndensity = " << kRho << "\nsteps = 1000000000\nsnapshots = false\n\n";
  o << "[cell]\nperiodic = true\nsize = [" << pitch * c.nx << ", " << pitch * c.ny << "]\n\n";
  unsigned long long lcg = 2463534242ull;
  auto rnd = [&]() {
    lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(lcg >> 11) / 9007199254740992.0;
  };
  for (int j = 0; j < c.ny; ++j)
    for (int i = 0; i < c.nx; ++i) {
      const Shape& s = shapes[static_cast<std::size_t>(j * c.nx + i)];
      const double cx = (i + 0.5) * pitch, cy = (j + 0.5) * pitch, a = 2.0 * M_PI * rnd();
      o << "[[grain]]\nelements = [";
      for (std::size_t k = 0; k < s.size(); ++k) {
        const double x = cx + std::cos(a) * s[k].x - std::sin(a) * s[k].y;
        const double y = cy + std::sin(a) * s[k].x + std::cos(a) * s[k].y;
        o << (k ? ", " : "") << "[" << x << ", " << y << ", " << s[k].r << "]";
      }
      o << "]\n";
    }
  o << "\n[[engine]]\ntype = \"verlet_collider\"\n";
  o << "[[engine]]\ntype = \"linear_spring\"\nkn = " << kKn << "\nks = " << kKn * c.ks_over_kn << "\nmu = " << c.mu << "\n";
  if (c.cohesion > 0.0) o << "cohesion = " << c.cohesion << "\n";
  o << "[[engine]]\ntype = \"local_damping\"\nlambda = 0.2\n";
  o << "[[engine]]\ntype = \"leapfrog\"\n";
  o << "[[engine]]\ntype = \"critical_timestep\"\nsafety = 0.25\n";
  return o.str();
}

double ledger_error(const Scene& s, double& in_out) {
  const EnergyLedger& e = s.energy;
  const double in = e.initial + e.boundary_work + e.gravity_work;
  const double out = s.elastic_energy + s.kinetic_centred + e.friction_dissipation + e.viscous_dissipation +
                     e.local_damping_dissipation + e.dashpot_dissipation;
  in_out = std::max(std::fabs(in), std::fabs(out));
  return (in - out) / std::max(in_out, 1e-300);
}

Outcome run_case(const Case& c) {
  Outcome out;
  double d_mean = 0.0;
  LoadedScene l = test::load(scene_text(c, d_mean));
  Scene& s = l.scene;
  setup_engines(s);
  double r_min = 1e300;
  for (double r : s.elements.radius) r_min = std::min(r_min, r);
  const double rate = c.inertial / (d_mean * std::sqrt(kRho / c.sigma0));  // 1/s
  const double rate_c = 10.0 * rate;                                       // compaction, 1/s
  std::vector<long long> scratch;
  const int block = 20;
  auto clampd = [](double v) { return std::clamp(v, -1.0, 1.0); };
  // Ledger samples, checked once the energy scale is known (see the header).
  std::vector<std::pair<double, double>> ledger;  // (error, scale)
  bool finite = true;
  auto run_block = [&]() {
    for (int i = 0; i < block; ++i) {
      advance(s, 1);
      out.max_overlap = std::max(out.max_overlap, s.max_overlap_ratio);
    }
    for (const ElementPair& p : s.pairs) {
      if (!p.touching) continue;
      Vec2 image;
      const Vec2 sep = pair_separation(s, p, image);
      const double ov = s.elements.radius[p.a] + s.elements.radius[p.b] - norm(sep);
      out.max_overlap_rmin = std::max(out.max_overlap_rmin, ov / r_min);
    }
    double scale;
    const double err = ledger_error(s, scale);
    ledger.push_back({err, scale});
    for (std::size_t g = 0; g < s.grains.size(); ++g)
      finite = finite && std::isfinite(s.grains.x[g]) && std::isfinite(s.grains.y[g]) && std::isfinite(s.grains.vx[g]) &&
               std::isfinite(s.grains.vy[g]) && std::isfinite(s.grains.omega[g]);
    finite = finite && std::isfinite(err) && std::isfinite(s.elastic_energy);
    return finite;
  };
  const auto t0 = std::chrono::steady_clock::now();
  // Compaction: servo on both axes.
  const long long cap = static_cast<long long>(2.0 / (rate_c * s.dt));  // strain 2 at rate_c: never reached
  for (long long n = 0; n < cap && finite; n += block) {
    const Observation o = observe(s, scratch);
    if (std::fabs(o.sxx - c.sigma0) < 0.05 * c.sigma0 && std::fabs(o.syy - c.sigma0) < 0.05 * c.sigma0) break;
    s.cell.velocity_gradient = {-rate_c * clampd(2.0 * (c.sigma0 - o.sxx) / c.sigma0), 0.0, 0.0,
                                -rate_c * clampd(2.0 * (c.sigma0 - o.syy) / c.sigma0)};
    run_block();
  }
  // Shear: constant axial rate, lateral stress held.
  const double h0 = s.cell.h.yy;
  while (finite && std::log(h0 / s.cell.h.yy) < c.strain) {
    const Observation o = observe(s, scratch);
    s.cell.velocity_gradient = {-4.0 * rate * clampd(2.0 * (c.sigma0 - o.sxx) / c.sigma0), 0.0, 0.0, -rate};
    run_block();
  }
  s.cell.velocity_gradient = Mat2::zero();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Observation o = observe(s, scratch);
  out.eps_yy = std::log(h0 / s.cell.h.yy);
  out.sxx = o.sxx;
  out.syy = o.syy;
  out.steps = s.step;
  EXPECT_TRUE(finite) << c.name << ": non-finite state at step " << s.step;
  const double final_scale = ledger.back().second;
  std::size_t worst_at = 0;
  for (std::size_t k = 0; k < ledger.size(); ++k)
    if (ledger[k].second > 1e-6 * final_scale && std::fabs(ledger[k].first) > out.max_energy_error) {
      out.max_energy_error = std::fabs(ledger[k].first);
      worst_at = k;
    }
  out.worst_step = static_cast<long long>(worst_at + 1) * block;
  out.worst_scale = ledger[worst_at].second / final_scale;
  out.final_energy_error = ledger.back().first;

  // No grain has left the cell: after a forced rebuild (which wraps), every centroid's reduced
  // coordinates are in [0, 1) up to roundoff.
  s.pairs_valid = false;
  advance(s, 1);
  const Mat2 hinv = s.cell.h.inverse();
  for (std::size_t g = 0; g < s.grains.size(); ++g) {
    const Vec2 r = hinv * Vec2{s.grains.x[g], s.grains.y[g]};
    EXPECT_TRUE(r.x >= -1e-12 && r.x < 1.0 + 1e-12 && r.y >= -1e-12 && r.y < 1.0 + 1e-12)
        << c.name << ": grain " << g << " at reduced (" << r.x << ", " << r.y << ")";
  }
  std::printf("%-26s %4zu grains %5zu elements %7lld steps %5.1f s: eps_yy %.3f sxx %.3g syy %.3g Pa, max overlap %.3e (%.3e r_min), "
              "max |energy_error| %.3e (step %lld, scale %.1e of final; final %.3e)\n",
              c.name.c_str(), s.grains.size(), s.elements.size(), out.steps, out.seconds, out.eps_yy, out.sxx, out.syy,
              out.max_overlap, out.max_overlap_rmin, out.max_energy_error, out.worst_step, out.worst_scale, out.final_energy_error);
  return out;
}

void check(const Case& c) {
  const Outcome o = run_case(c);
  EXPECT_LT(o.max_overlap, c.overlap_bound) << c.name;
  EXPECT_LT(o.max_energy_error, 0.01) << c.name;
  EXPECT_GE(o.eps_yy, c.strain) << c.name;
}

Case base(const std::string& name) {
  Case c;
  c.name = name;
  c.shape = [](int) { return trimer(kR); };
  return c;
}

TEST(StabilityCases, TinyElementsAndHeavilyOverlappingMembers) {
  Case c = base("tiny_and_overlapping");
  c.shape = [](int) { return tiny_and_overlapping(kR); };
  // A tiny element (0.05 R) carries a contact alone: its overlap relative to its own radius is 20x
  // that of a full element at the same force.
  c.overlap_bound = 0.25;
  check(c);
}

TEST(StabilityCases, OneAndHundredElementGrainsTogether) {
  Case c = base("1_and_100_elements");
  c.nx = c.ny = 5;
  c.shape = [](int site) { return site % 6 == 0 ? hundred(1.5 * kR) : disc(kR); };
  c.overlap_bound = 0.25;  // the ring elements are 0.08 R
  check(c);
}

TEST(StabilityCases, RadiusRatio1To10) {
  Case c = base("radius_ratio_10");
  // 8 x 8 sites: the collider needs a cell at least 3 x (2 r_max + skin) wide, and the loose lattice
  // of big and small discs compacts by a factor ~1.5 in each direction.
  c.nx = c.ny = 8;
  c.shape = [](int site) { return site % 2 == 0 ? disc(2.0 * kR) : disc(0.2 * kR); };
  c.overlap_bound = 0.1;  // a 0.2 R disc squeezed between two 2 R discs carries their chain force
  check(c);
}

TEST(StabilityCases, Frictionless) {
  Case c = base("mu_0");
  c.mu = 0.0;
  check(c);
}

TEST(StabilityCases, FrictionOne) {
  Case c = base("mu_1");
  c.mu = 1.0;
  check(c);
}

TEST(StabilityCases, KsOverKnOne) {
  Case c = base("ks_kn_1");
  check(c);
}

TEST(StabilityCases, KsOverKnTenth) {
  Case c = base("ks_kn_0.1");
  c.ks_over_kn = 0.1;
  check(c);
}

TEST(StabilityCases, Cohesion) {
  Case c = base("cohesion");
  c.cohesion = 0.1 * 1e6 * 2.0 * kR;  // a tenth of sigma0 times a grain diameter, N/m
  check(c);
}

TEST(StabilityCases, LowConfinement) {
  Case c = base("sigma0_0.1MPa");
  c.sigma0 = 1e5;
  check(c);
}

TEST(StabilityCases, HighConfinement) {
  Case c = base("sigma0_4MPa");
  c.sigma0 = 4e6;
  // Overlaps scale with the stress: 4x the base case's confinement (bound 0.05), peak axial stress
  // ~2e7 Pa; a mean overlap of sigma d / kn ~ 1.6e-2 r at the peak, force chains a few times that.
  c.overlap_bound = 0.1;
  check(c);
}

TEST(StabilityCases, LargeStrain) {
  Case c = base("strain_40pct");
  c.strain = 0.4;
  check(c);
}

TEST(StabilityCases, FastStrainRate) {
  Case c = base("fast_I_1e-2");
  c.inertial = 1e-2;
  check(c);
}

}  // namespace
}  // namespace clump2d
