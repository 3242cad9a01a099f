#include "plugin/leapfrog.hpp"

#include <cmath>

#include "core/scene.hpp"

namespace clump2d {

void Leapfrog::step(Scene& scene) {
  auto& g = scene.grains;
  const double dt = scene.dt;
  const std::size_t n = g.size();
  const bool periodic = scene.cell.periodic;
  const Mat2 l = scene.cell.velocity_gradient;

  // Work of the boundaries over this step, with the forces of this step (J/m):
  // walls: force on the grains (-wall.force) times the wall displacement;
  // cell:  -A sigma : L dt = -(sum f (x) l) : L dt, the power the affine field feeds the contacts.
  double boundary = 0.0;
  for (const Wall& w : scene.walls) boundary -= dot(w.force, w.velocity) * dt;
  if (periodic) {
    const Mat2& v = scene.contact_virial;
    boundary -= (v.xx * l.xx + v.xy * l.xy + v.yx * l.yx + v.yy * l.yy) * dt;
  }

  // Gravity work and kinetic energy refer to t_n, the time of this step's forces and elastic
  // energy: the work of the previous drift x_{n-1} -> x_n (none before the first step), and the
  // time-centred 1/2 m v(n-1/2) . v(n+1/2). Then initial + gravity_work = kinetic + elastic holds
  // exactly in free fall and to O(dt^2) in contact (with m g . v(n+1/2) dt and 1/2 m v(n+1/2)^2 it
  // was off by O(dt) every step).
  double gravity_work = 0.0, kinetic = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t blocked = g.blocked[i];
    const double vx0 = g.vx[i], vy0 = g.vy[i], w0 = g.omega[i];
    // Gravity works only on free DOFs. A blocked DOF moves at its prescribed velocity and, like a
    // wall, works on the grains it touches with minus the force it receives (its gravity, which
    // the integrator ignores, taken out).
    const double gx = (blocked & 1) ? 0.0 : scene.gravity.x, gy = (blocked & 2) ? 0.0 : scene.gravity.y;
    if (scene.step > 0) gravity_work += g.mass[i] * (gx * vx0 + gy * vy0) * dt;
    if (blocked & 1) boundary -= (g.fx[i] - g.mass[i] * scene.gravity.x) * vx0 * dt;
    if (blocked & 2) boundary -= (g.fy[i] - g.mass[i] * scene.gravity.y) * vy0 * dt;
    if (blocked & 4) boundary -= g.torque[i] * w0 * dt;
    if (!(blocked & 1)) g.vx[i] += g.fx[i] * g.inv_mass[i] * dt;
    if (!(blocked & 2)) g.vy[i] += g.fy[i] * g.inv_mass[i] * dt;
    if (!(blocked & 4)) g.omega[i] += g.torque[i] * g.inv_inertia[i] * dt;
    double dx = g.vx[i] * dt, dy = g.vy[i] * dt;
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
    kinetic += 0.5 * (mx * vx0 * g.vx[i] + my * vy0 * g.vy[i] + j * w0 * g.omega[i]);
    scene.update_element_positions(i);
  }
  scene.energy.gravity_work += gravity_work;
  scene.energy.boundary_work += boundary;
  scene.kinetic_centred = kinetic;
  // The conserved total is kinetic_centred + elastic at t_0, known only once the laws have run
  // (initial overlaps store energy too).
  if (scene.step == 0) scene.energy.initial = kinetic + scene.elastic_energy;
  for (Wall& w : scene.walls) w.point = w.point + dt * w.velocity;
  if (periodic) scene.cell.h = scene.cell.h + dt * (l * scene.cell.h);
}

}  // namespace clump2d
