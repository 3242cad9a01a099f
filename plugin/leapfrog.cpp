#include "plugin/leapfrog.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "core/input_error.hpp"
#include "core/parallel.hpp"
#include "core/scene.hpp"
#include "core/state_io.hpp"
#include "plugin/critical_timestep.hpp"

namespace clump2d {

// A fixed dt (no critical_timestep engine) that the integrator cannot run. Central differences are
// stable only for omega_max dt < 2. For any contact of a grain a that is free to translate, the
// Rayleigh quotient of the mode "a moves along the contact normal" is kn / m_a, so omega_max^2 >=
// kn / m_a as soon as a touches anything: above dt_limit = 2 sqrt(m_min / kn) (m_min the lightest
// free grain) the run is unstable from the first contact of that grain, whatever the packing.
// The bound needs no contact to exist, so a fresh run, a resumed one and one --from a state agree.
// Before any contact exists (a fresh run) it is at least 2.8x critical_timestep's estimate: each
// of the 2 contacts assumed per element adds at least 4 kn / m to a translation row, so the bound
// there is omega^2 >= 8 kn / m_min. A dt up to the estimate passes; between the two the run
// guards (exit 3) are the judge.
void Leapfrog::setup(Scene& scene) {
  if (scene.allow_unstable_dt || !(scene.stiffness.kn > 0.0)) return;
  for (const auto& e : scene.engines)
    if (std::string(e->type()) == "critical_timestep") return;  // it sets dt, and checks its safety
  const auto& g = scene.grains;
  double m_min = std::numeric_limits<double>::infinity();  // kg/m
  for (std::size_t i = 0; i < g.size(); ++i)
    if ((g.blocked[i] & 3u) == 0) m_min = std::min(m_min, g.mass[i]);
  if (!std::isfinite(m_min)) return;  // no grain can translate
  const double limit = 2.0 * std::sqrt(m_min / scene.stiffness.kn);  // s
  if (!(scene.dt > limit)) return;
  std::ostringstream o;
  o.precision(4);
  o << "dt = " << scene.dt << " s is above 2 sqrt(m_min / kn) = " << limit << " s (lightest free grain " << m_min
    << " kg/m, kn " << scene.stiffness.kn << " N/m^2): one contact of that grain is already unstable (leapfrog "
    << "needs omega dt < 2); critical_timestep would set " << critical_timestep(scene, 2.0)
    << " s at safety 1. Lower dt, list critical_timestep, or set scene.allow_unstable_dt = true";
  throw InputError(scene.scene_file, "scene.dt", o.str());
}

void Leapfrog::step(Scene& scene) {
  auto& g = scene.grains;
  const double dt = scene.dt;
  const std::size_t n = g.size();
  const bool periodic = scene.cell.periodic;
  const Mat2 l = scene.cell.velocity_gradient;

  // Work of the boundaries (J/m): walls: force on the grains (-wall.force) times the wall
  // displacement; cell: -A sigma : L dt = -(sum f (x) l) : L dt, the power the affine field feeds
  // the contacts; blocked DOFs (below): minus the force they receive times their displacement.
  // Trapezoid rule (see the header): `boundary` collects the second half of the last drift's work
  // (this step's forces times that drift), `ahead` the first half of this drift's (this step's forces
  // times the coming displacement), kept for the next step. With the whole of `ahead` booked now,
  // as before, the ledger ran one drift ahead of the elastic energy (first order in dt).
  const std::size_t nw = scene.walls.size();
  prev_.resize(4 + 2 * nw + 3 * n, 0.0);
  const Mat2& v = scene.contact_virial;
  double boundary = 0.0, ahead = 0.0;
  if (has_prev_) {
    boundary += 0.5 * pending_;
    for (std::size_t k = 0; k < nw; ++k)
      boundary -= 0.5 * (scene.walls[k].force.x * prev_[4 + 2 * k] + scene.walls[k].force.y * prev_[5 + 2 * k]);
    if (periodic) boundary -= 0.5 * (v.xx * prev_[0] + v.xy * prev_[1] + v.yx * prev_[2] + v.yy * prev_[3]);
  }
  for (std::size_t k = 0; k < nw; ++k) {
    const Wall& w = scene.walls[k];
    ahead -= dot(w.force, w.velocity) * dt;
    prev_[4 + 2 * k] = w.velocity.x * dt;
    prev_[5 + 2 * k] = w.velocity.y * dt;
  }
  if (periodic) ahead -= (v.xx * l.xx + v.xy * l.xy + v.yx * l.yx + v.yy * l.yy) * dt;
  prev_[0] = periodic ? l.xx * dt : 0.0;
  prev_[1] = periodic ? l.xy * dt : 0.0;
  prev_[2] = periodic ? l.yx * dt : 0.0;
  prev_[3] = periodic ? l.yy * dt : 0.0;

  // Gravity work and kinetic energy refer to t_n, the time of this step's forces and elastic
  // energy: the work of the previous drift x_{n-1} -> x_n (none before the first step), and the
  // time-centred 1/2 m v(n-1/2) . v(n+1/2). Then initial + gravity_work = kinetic + elastic holds
  // exactly in free fall and to O(dt^2) in contact (with m g . v(n+1/2) dt and 1/2 m v(n+1/2)^2 it
  // was off by O(dt) every step).
  // Per grain in parallel (each grain writes only its own state and its elements); the four sums
  // go through fixed blocks of kReductionBlock grains combined in block order, so the ledger has
  // the same bits for any thread count.
  const std::size_t blocks = (n + kReductionBlock - 1) / kReductionBlock;
  block_sums_.assign(6 * blocks, 0.0);
  if (reach_ < 0.0 || reach_elements_ != scene.elements.size()) {
    reach_ = 0.0;
    const auto& el = scene.elements;
    for (std::size_t e = 0; e < el.size(); ++e) reach_ = std::max(reach_, std::hypot(el.ox[e], el.oy[e]));
    reach_elements_ = el.size();
  }
  const bool has_prev = has_prev_;
  double* prev = prev_.data();
  const int threads = scene.elements.size() >= min_parallel_items() ? step_threads() : 1;
  const std::ptrdiff_t block_count = static_cast<std::ptrdiff_t>(blocks);
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1)
  for (std::ptrdiff_t k = 0; k < block_count; ++k) {
    double gw = 0.0, bw = 0.0, aw = 0.0, ke = 0.0, drift2 = 0.0, spin = 0.0;
    const std::size_t i0 = static_cast<std::size_t>(k) * kReductionBlock;
    const std::size_t i1 = std::min(n, i0 + kReductionBlock);
    for (std::size_t i = i0; i < i1; ++i) {
      const std::uint8_t blocked = g.blocked[i];
      const double vx0 = g.vx[i], vy0 = g.vy[i], w0 = g.omega[i];
      // Gravity works only on free DOFs. A blocked DOF moves at its prescribed velocity and, like a
      // wall, works on the grains it touches with minus the force it receives (its gravity, which
      // the integrator ignores, taken out).
      const double gx = (blocked & 1) ? 0.0 : scene.gravity.x, gy = (blocked & 2) ? 0.0 : scene.gravity.y;
      if (has_prev) gw += g.mass[i] * (gx * vx0 + gy * vy0) * dt;
      if (blocked) {
        const double fbx = g.fx[i] - g.mass[i] * scene.gravity.x, fby = g.fy[i] - g.mass[i] * scene.gravity.y;
        double* d = &prev[4 + 2 * nw + 3 * i];
        if (has_prev) bw -= 0.5 * (fbx * d[0] + fby * d[1] + g.torque[i] * d[2]);
        d[0] = (blocked & 1) ? vx0 * dt : 0.0;
        d[1] = (blocked & 2) ? vy0 * dt : 0.0;
        d[2] = (blocked & 4) ? w0 * dt : 0.0;
        aw -= fbx * d[0] + fby * d[1] + g.torque[i] * d[2];
      }
      if (!(blocked & 1)) g.vx[i] += g.fx[i] * g.inv_mass[i] * dt;
      if (!(blocked & 2)) g.vy[i] += g.fy[i] * g.inv_mass[i] * dt;
      if (!(blocked & 4)) g.omega[i] += g.torque[i] * g.inv_inertia[i] * dt;
      double dx = g.vx[i] * dt, dy = g.vy[i] * dt;
      // For the runner's tunnelling guard: how far an element of this grain moves against its
      // neighbours (the affine part moves neighbours alike).
      drift2 = std::max(drift2, dx * dx + dy * dy);
      spin = std::max(spin, std::fabs(g.omega[i]));
      if (periodic) {
        dx += (l.xx * g.x[i] + l.xy * g.y[i]) * dt;
        dy += (l.yx * g.x[i] + l.yy * g.y[i]) * dt;
      }
      g.x[i] += dx;
      g.y[i] += dy;
      g.theta[i] += g.omega[i] * dt;
      // Free DOFs only, as kinetic_energy(): prescribed motion is the driver's, not the grains'.
      const double mx = (blocked & 1) ? 0.0 : g.mass[i], my = (blocked & 2) ? 0.0 : g.mass[i];
      const double j = (blocked & 4) ? 0.0 : g.inertia[i];
      ke += 0.5 * (mx * vx0 * g.vx[i] + my * vy0 * g.vy[i] + j * w0 * g.omega[i]);
      scene.update_element_positions(i);
    }
    double* sums = &block_sums_[6 * static_cast<std::size_t>(k)];
    sums[0] = gw;
    sums[1] = bw;
    sums[2] = aw;
    sums[3] = ke;
    sums[4] = drift2;
    sums[5] = spin;
  }
  double gravity_work = 0.0, kinetic = 0.0, drift2 = 0.0, spin = 0.0;
  for (std::size_t k = 0; k < blocks; ++k) {
    gravity_work += block_sums_[6 * k];
    boundary += block_sums_[6 * k + 1];
    ahead += block_sums_[6 * k + 2];
    kinetic += block_sums_[6 * k + 3];
    drift2 = std::max(drift2, block_sums_[6 * k + 4]);
    spin = std::max(spin, block_sums_[6 * k + 5]);
  }
  // A bound (m) on any element's displacement this step: the largest centroid drift plus the
  // largest rotation times the largest element offset; NaN propagates (std::max keeps a NaN
  // first argument only, so test it explicitly).
  scene.max_step_displacement = std::isfinite(drift2) && std::isfinite(spin) ? std::sqrt(drift2) + spin * dt * reach_
                                                                              : std::numeric_limits<double>::quiet_NaN();
  scene.energy.gravity_work += gravity_work;
  scene.energy.boundary_work += boundary;
  pending_ = ahead;
  has_prev_ = true;
  scene.kinetic_centred = kinetic;
  // The conserved total is kinetic_centred + elastic at the run's first step, known only once the
  // laws have run (initial overlaps store energy too). A run --from a state starts its ledger so.
  if (!has_prev) scene.energy.initial = kinetic + scene.elastic_energy;
  for (Wall& w : scene.walls) w.point = w.point + dt * w.velocity;
  if (periodic) scene.cell.h = scene.cell.h + dt * (l * scene.cell.h);
}

void Leapfrog::save_state(StateWriter& w) const {
  w.u64(has_prev_ ? 1 : 0);
  w.f64(pending_);
  w.f64s(prev_);
}

void Leapfrog::load_state(StateReader& r) {
  has_prev_ = r.u64() != 0;
  pending_ = r.finite_f64("leapfrog.pending");
  prev_ = r.finite_f64s("leapfrog.prev");
}

}  // namespace clump2d
