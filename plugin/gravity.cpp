#include "plugin/gravity.hpp"

#include "core/scene.hpp"

namespace clump2d {

void Gravity::setup(Scene& scene) { scene.gravity = g_; }

void Gravity::step(Scene& scene) {
  auto& gr = scene.grains;
  for (std::size_t i = 0; i < gr.size(); ++i) {
    gr.fx[i] += gr.mass[i] * g_.x;
    gr.fy[i] += gr.mass[i] * g_.y;
  }
}

}  // namespace clump2d
