#include "protocols/protocol.hpp"

#include "core/engine.hpp"
#include "core/scene.hpp"

namespace clump2d {

std::vector<const Protocol*> protocols_of(const Scene& scene) {
  std::vector<const Protocol*> out;
  for (const auto& e : scene.engines)
    if (const auto* p = dynamic_cast<const Protocol*>(e.get())) out.push_back(p);
  return out;
}

Protocol::Stage current_stage(const std::vector<const Protocol*>& protocols) {
  Protocol::Stage stage;
  for (const Protocol* p : protocols)
    if (p->current_stage(stage)) return stage;
  return {"run", 0};
}

Protocol::Stage current_stage(const Scene& scene) {
  Protocol::Stage stage;
  for (const auto& e : scene.engines)
    if (const auto* p = dynamic_cast<const Protocol*>(e.get()); p && p->current_stage(stage)) return stage;
  return {"run", 0};
}

Vec2 strain_reference(const Scene& scene) {
  Vec2 size;
  for (const auto& e : scene.engines)
    if (const auto* p = dynamic_cast<const Protocol*>(e.get()); p && p->strain_reference(size)) return size;
  return scene.initial_domain;
}

}  // namespace clump2d
