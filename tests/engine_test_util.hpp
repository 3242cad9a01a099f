// Helpers shared by the tests/test_engine_*.cpp verification tests: scenes built from TOML text
// through the real reader (so the tests exercise the same path as `clump2d run`), and small
// observables computed independently of the engine (momenta, time-centred kinetic energy).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "bench/prepared_state.hpp"
#include "core/scene.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

namespace clump2d::test {

// The bench case of the tests that need a dense prepared biaxial state (tiling, renumbering): 100
// grains with coarse circles (fidelity 0.05, at most 4 a grain), a few seconds to prepare.
inline BenchCase small_bench_case() {
  BenchCase c;
  c.grains = 100;
  c.fidelity = 0.05;
  c.min_radius = 0.1;
  c.max_circles = 4;
  return c;
}

// Full-precision number for TOML text.
inline std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  std::string s = o.str();
  // TOML needs a digit after the exponent sign and accepts 1e-05, but "inf"/"nan" are spelt out;
  // the tests only pass finite values. Integers are fine as floats for number keys.
  return s;
}

inline LoadedScene load(const std::string& toml) { return read_scene_text(toml, "<test scene>", "."); }

// The velocities of all grains, to form the time-centred kinetic energy across one step.
struct Velocities {
  std::vector<double> vx, vy, omega;
};
inline Velocities velocities(const Scene& s) { return {s.grains.vx, s.grains.vy, s.grains.omega}; }

// Kinetic energy at the force evaluation time t_n of the step that took the velocities from
// `before` (v(n-1/2)) to the current ones (v(n+1/2)): 1/2 m v(n-1/2) . v(n+1/2). For a linear
// spring, leapfrog conserves this plus the spring energy at x_n exactly; 1/2 m v(n+1/2)^2 alone is
// off by O(omega dt) relative while a contact is loaded. J/m.
inline double kinetic_centred(const Scene& s, const Velocities& before) {
  double e = 0.0;
  for (std::size_t g = 0; g < s.grains.size(); ++g)
    e += 0.5 * s.grains.mass[g] * (before.vx[g] * s.grains.vx[g] + before.vy[g] * s.grains.vy[g]) +
         0.5 * s.grains.inertia[g] * before.omega[g] * s.grains.omega[g];
  return e;
}

// Linear momentum (kg/s per m) and angular momentum about the origin (kg m/s per m... i.e.
// kg m^2/s per m) of the current state: sum m x x v + J omega.
inline void momenta(const Scene& s, double& px, double& py, double& lz, double& p_scale, double& l_scale) {
  px = py = lz = p_scale = l_scale = 0.0;
  const auto& g = s.grains;
  for (std::size_t i = 0; i < g.size(); ++i) {
    px += g.mass[i] * g.vx[i];
    py += g.mass[i] * g.vy[i];
    const double orbital = g.mass[i] * (g.x[i] * g.vy[i] - g.y[i] * g.vx[i]);
    lz += orbital + g.inertia[i] * g.omega[i];
    p_scale += g.mass[i] * std::hypot(g.vx[i], g.vy[i]);
    l_scale += std::fabs(orbital) + std::fabs(g.inertia[i] * g.omega[i]);
  }
}

// FNV-1a over the bytes of the mechanical state (positions, angles, velocities, spins).
inline std::uint64_t state_hash(const Scene& s) {
  std::uint64_t h = 14695981039346656037ull;
  auto mix = [&](const std::vector<double>& v) {
    const unsigned char* p = reinterpret_cast<const unsigned char*>(v.data());
    for (std::size_t i = 0; i < v.size() * sizeof(double); ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  };
  for (const auto* v : {&s.grains.x, &s.grains.y, &s.grains.theta, &s.grains.vx, &s.grains.vy, &s.grains.omega})
    mix(*v);
  return h;
}

}  // namespace clump2d::test
