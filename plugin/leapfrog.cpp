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
  scene.energy.boundary_work += boundary;

  double gravity_work = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t blocked = g.blocked[i];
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
    gravity_work += g.mass[i] * (scene.gravity.x * g.vx[i] + scene.gravity.y * g.vy[i]) * dt;
    scene.update_element_positions(i);
  }
  scene.energy.gravity_work += gravity_work;
  for (Wall& w : scene.walls) w.point = w.point + dt * w.velocity;
  if (periodic) scene.cell.h = scene.cell.h + dt * (l * scene.cell.h);
}

}  // namespace clump2d
