#include "core/contact_model.hpp"

#include "core/engine.hpp"
#include "core/scene.hpp"

namespace clump2d {

std::vector<ContactModel*> contact_models(Scene& scene) {
  std::vector<ContactModel*> out;
  for (auto& e : scene.engines)
    if (auto* law = dynamic_cast<ContactModel*>(e.get())) out.push_back(law);
  return out;
}

std::vector<const ContactModel*> contact_models(const Scene& scene) {
  std::vector<const ContactModel*> out;
  for (const auto& e : scene.engines)
    if (const auto* law = dynamic_cast<const ContactModel*>(e.get())) out.push_back(law);
  return out;
}

void override_friction(const std::vector<ContactModel*>& laws, double mu) {
  for (ContactModel* law : laws) law->override_friction(mu);
}

}  // namespace clump2d
