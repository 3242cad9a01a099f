#include "plugin/local_damping.hpp"

#include <cmath>
#include <cstdint>

#include "core/scene.hpp"

namespace clump2d {

LocalDamping::LocalDamping(ParamValues p)
    : Engine(std::move(p)), lambda_(params_.number("lambda")), predicted_(params_.string("velocity") == "predicted") {}

std::vector<ParamSpec> LocalDamping::param_specs() {
  return {number("lambda", "-", std::nullopt, 0.0, 1.0, "damping fraction of each force component", true),
          choice("velocity", "half_step", {"half_step", "predicted"},
                 "velocity whose sign decides: v(t-dt/2) (PFC) or v + a dt/2 (YADE NewtonIntegrator)")};
}

namespace {
// Damped force component and its dissipated power sign convention: returns the force reduction.
inline double reduction(double force, double velocity, double inv_mass, double dt, double lambda, bool predicted) {
  const double v = predicted ? velocity + 0.5 * force * inv_mass * dt : velocity;
  if (v == 0.0) return 0.0;
  // Reduce the magnitude when the force drives the motion, increase it when it opposes: the
  // damping force is always -lambda |F| sign(v).
  return lambda * std::fabs(force) * (v > 0.0 ? 1.0 : -1.0);
}
}  // namespace

void LocalDamping::step(Scene& scene) {
  auto& g = scene.grains;
  const double dt = scene.dt;
  double work = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    // Blocked DOFs move at their prescribed velocity: no damping (as global_damping), else the
    // dissipation is booked at a predicted velocity the DOF never has and the ledger does not close.
    const std::uint8_t blocked = g.blocked[i];
    const double rx = (blocked & 1) ? 0.0 : reduction(g.fx[i], g.vx[i], g.inv_mass[i], dt, lambda_, predicted_);
    const double ry = (blocked & 2) ? 0.0 : reduction(g.fy[i], g.vy[i], g.inv_mass[i], dt, lambda_, predicted_);
    const double rt = (blocked & 4) ? 0.0 : reduction(g.torque[i], g.omega[i], g.inv_inertia[i], dt, lambda_, predicted_);
    g.fx[i] -= rx;
    g.fy[i] -= ry;
    g.torque[i] -= rt;
    // Dissipated over the step at the velocity the grain will have at mid-step.
    const double vx = g.vx[i] + 0.5 * g.fx[i] * g.inv_mass[i] * dt;
    const double vy = g.vy[i] + 0.5 * g.fy[i] * g.inv_mass[i] * dt;
    const double w = g.omega[i] + 0.5 * g.torque[i] * g.inv_inertia[i] * dt;
    work += (rx * vx + ry * vy + rt * w) * dt;
  }
  scene.energy.local_damping_dissipation += work;
}

}  // namespace clump2d
