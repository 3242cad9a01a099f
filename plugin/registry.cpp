// The effect rows of the registry: one row per effect a scene may list. To add an effect, write its
// file pair in plugin/ and add its row here; nothing else needs editing. The protocols' rows live a
// layer up (protocols/protocol_registry.cpp) and run/engine_registry.cpp joins the two lists.
#include "plugin/registry.hpp"

#include "plugin/contact_dashpot.hpp"
#include "plugin/critical_timestep.hpp"
#include "plugin/global_damping.hpp"
#include "plugin/gravity.hpp"
#include "plugin/hertz_mindlin.hpp"
#include "plugin/leapfrog.hpp"
#include "plugin/liggghts_hertz.hpp"
#include "plugin/liggghts_hooke_stiffness.hpp"
#include "plugin/linear_spring.hpp"
#include "plugin/local_damping.hpp"
#include "plugin/rolling_resistance.hpp"
#include "plugin/verlet_collider.hpp"
#include "plugin/yade_cundall_strack.hpp"

namespace clump2d {

const std::vector<EngineInfo>& effect_rows() {
  static const std::vector<EngineInfo> rows = {
      {"verlet_collider", "collider", "element-pair neighbour list: cell list + Verlet skin, periodic images",
       "YADE InsertionSortCollider; LIGGGHTS neighbor bin", &VerletCollider::param_specs, &make_engine<VerletCollider>},
      {"linear_spring", "law", "linear normal/tangential springs, Coulomb friction, optional cohesion (native frame)",
       "YADE Law2_ScGeom_FrictPhys_CundallStrack; LIGGGHTS gran hooke/stiffness", &LinearSpring::param_specs,
       &make_engine<LinearSpring>},
      {"yade_cundall_strack", "law", "YADE's Law2_ScGeom_FrictPhys_CundallStrack term by term (shear vector rotated with n)",
       "YADE Ig2_Sphere_Sphere_ScGeom + Law2_ScGeom_FrictPhys_CundallStrack; LIGGGHTS none",
       &YadeCundallStrack::param_specs, &make_engine<YadeCundallStrack>},
      {"liggghts_hooke_stiffness", "law",
       "LIGGGHTS' hooke/stiffness + tangential history term by term (m_eff dashpot, projected shear displacement)",
       "YADE none; LIGGGHTS pair gran model hooke/stiffness tangential history limitForce on",
       &LiggghtsHookeStiffness::param_specs, &make_engine<LiggghtsHookeStiffness>},
      {"hertz_mindlin", "law", "Hertz normal force, Mindlin tangential stiffness, Coulomb (elements as spheres in a slab)",
       "YADE Ip2_FrictMat_FrictMat_MindlinPhys + Law2_ScGeom_MindlinPhys_Mindlin; LIGGGHTS gran model hertz "
       "(other shear stiffness)", &HertzMindlin::param_specs, &make_engine<HertzMindlin>},
      {"liggghts_hertz", "law", "LIGGGHTS' hertz + tangential history term by term (restitution dashpot, projected shear)",
       "YADE none (hertz_mindlin is YADE's); LIGGGHTS pair gran model hertz tangential history limitForce on",
       &LiggghtsHertz::param_specs, &make_engine<LiggghtsHertz>},
      {"rolling_resistance", "moment", "rolling moment at every contact, spring and cap mu_r R |Fn|; composes with any law",
       "YADE none (Mindlin's includeMoment differs); LIGGGHTS rolling_friction epsd2", &RollingResistance::param_specs,
       &make_engine<RollingResistance>},
      {"contact_dashpot", "damping", "normal and tangential viscous dashpots, fraction of critical",
       "YADE ViscElPhys cn/cs; LIGGGHTS hooke damping term", &ContactDashpot::param_specs,
       &make_engine<ContactDashpot>},
      {"global_damping", "damping", "mass-proportional viscous damping alpha (1/s), as in BALL/DISC",
       "YADE none; LIGGGHTS fix viscous", &GlobalDamping::param_specs, &make_engine<GlobalDamping>},
      {"local_damping", "damping", "Cundall local non-viscous damping lambda",
       "YADE NewtonIntegrator(damping); LIGGGHTS none", &LocalDamping::param_specs, &make_engine<LocalDamping>},
      {"gravity", "field", "uniform gravitational acceleration", "YADE GravityEngine; LIGGGHTS fix gravity",
       &Gravity::param_specs, &make_engine<Gravity>},
      {"leapfrog", "integrator", "central-difference Newton-Euler for x, y, theta of each grain; cell and walls move",
       "YADE NewtonIntegrator; LIGGGHTS fix nve/sphere, fix rigid", &Leapfrog::param_specs, &make_engine<Leapfrog>},
      {"critical_timestep", "timestep", "dt = safety * critical timestep of translation and clump rotation (with rolling_resistance's moment spring)",
       "YADE GlobalStiffnessTimeStepper; LIGGGHTS none", &CriticalTimestep::param_specs,
       &make_engine<CriticalTimestep>},
  };
  return rows;
}

}  // namespace clump2d
