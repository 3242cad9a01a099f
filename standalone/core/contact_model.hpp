// The role of a contact law beside Engine (core/engine.hpp): what a protocol and the outputs ask a
// law, whatever its force model. Implemented by plugin/contact_law.hpp's ContactLaw; found by one
// dynamic_cast over the listed engines (contact_models), at setup or per output, never per step.
#pragma once

#include <vector>

namespace clump2d {

struct Scene;

class ContactModel {
 public:
  virtual ~ContactModel() = default;

  // The tangential force (N/m) at which an element pair (or, `wall`, an element-wall contact)
  // carrying normal force `normal_force` (N/m) slides this step (friction in force, cohesion
  // included). Read by outputs (the contact network's sliding flag), never per step.
  virtual double slip_limit(const Scene&, double normal_force, bool wall) const = 0;

  // Use Coulomb coefficient `mu` for element pairs from the next pass on, in place of the law's
  // own mu (a protocol stage that compacts with low friction sets it each step); element-wall
  // contacts keep the law's wall_mu (plugin/coulomb_friction.hpp says why). mu < 0 gives the law
  // its own mu back.
  virtual void override_friction(double mu) = 0;
};

// The listed engines that are contact laws, in the listed order (one dynamic_cast per engine: a
// protocol calls it at its setup and keeps the list).
std::vector<ContactModel*> contact_models(Scene&);
std::vector<const ContactModel*> contact_models(const Scene&);

// Sets (mu >= 0) or lifts (mu < 0) the friction override of each law in `laws`.
void override_friction(const std::vector<ContactModel*>& laws, double mu);

}  // namespace clump2d
