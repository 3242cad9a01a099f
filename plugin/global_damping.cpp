#include "plugin/global_damping.hpp"

#include "core/scene.hpp"

namespace clump2d {

void GlobalDamping::step(Scene& scene) {
  auto& g = scene.grains;
  double work = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double cx = alpha_ * g.mass[i] * g.vx[i], cy = alpha_ * g.mass[i] * g.vy[i];
    const double ct = alpha_ * g.inertia[i] * g.omega[i];
    g.fx[i] -= cx;
    g.fy[i] -= cy;
    g.torque[i] -= ct;
    work += (cx * g.vx[i] + cy * g.vy[i] + ct * g.omega[i]) * scene.dt;
  }
  scene.energy.viscous_dissipation += work;
}

}  // namespace clump2d
