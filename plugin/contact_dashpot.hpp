// contact_dashpot: viscous dashpots in parallel with the contact springs, normal and tangential,
// each a fraction zeta of the critical damping of the two-grain contact oscillator:
//   c_n = 2 zeta_n sqrt(m_eff kn),  c_t = 2 zeta_t sqrt(m_eff ks),  m_eff = m_a m_b / (m_a + m_b)
// (m_eff = the grain's mass against a wall). For a linear spring and an unclipped dashpot the
// coefficient of restitution is exp(-pi zeta / sqrt(1 - zeta^2)). With no_tension (default) the
// dashpot may not make the total normal force attractive (then restitution is a little higher).
// The dashpot force does not enter the Coulomb limit of the spring (PFC's convention).
// YADE: ViscElPhys' cn/cs (Law2_ScGeom_ViscElPhys_Basic); LIGGGHTS: the damping term of hooke.
#pragma once

#include "core/engine.hpp"
#include "plugin/pair_loop.hpp"

namespace clump2d {

class ContactDashpot final : public Engine {
 public:
  explicit ContactDashpot(ParamValues p);
  static std::vector<ParamSpec> param_specs();
  const char* type() const override { return "contact_dashpot"; }
  void step(Scene& scene) override;

 private:
  double zeta_n_, zeta_t_;
  bool no_tension_;
  PairPassScratch scratch_;  // the pair pass's per-thread active lists and contributions (pair_loop.hpp)
};

}  // namespace clump2d
