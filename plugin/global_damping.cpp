#include "plugin/global_damping.hpp"

#include <cstdint>

#include "core/scene.hpp"

namespace clump2d {

void GlobalDamping::step(Scene& scene) {
  auto& g = scene.grains;
  double work = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    // A blocked DOF moves at its prescribed velocity whatever force it gets (a driven boundary
    // grain, a clamped clump): damping it would only book a fictitious alpha m v^2 as dissipation
    // that the driver pays for as boundary work.
    const std::uint8_t blocked = g.blocked[i];
    const double cx = (blocked & 1) ? 0.0 : alpha_ * g.mass[i] * g.vx[i];
    const double cy = (blocked & 2) ? 0.0 : alpha_ * g.mass[i] * g.vy[i];
    const double ct = (blocked & 4) ? 0.0 : alpha_ * g.inertia[i] * g.omega[i];
    g.fx[i] -= cx;
    g.fy[i] -= cy;
    g.torque[i] -= ct;
    work += (cx * g.vx[i] + cy * g.vy[i] + ct * g.omega[i]) * scene.dt;
  }
  scene.energy.viscous_dissipation += work;
}

}  // namespace clump2d
