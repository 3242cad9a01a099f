#include "protocols/biaxial_protocol.hpp"

#include <cmath>
#include <cstdio>

#include "core/contact_model.hpp"
#include "core/input_error.hpp"
#include "protocols/observables.hpp"
#include "core/scene.hpp"
#include "protocols/circular_boundary.hpp"
#include "protocols/compact_stage.hpp"
#include "protocols/consolidate_stage.hpp"

namespace clump2d {

BiaxialProtocol::~BiaxialProtocol() = default;

bool BiaxialProtocol::refine_observation(const Scene& scene, Observation& o) const {
  return seq_.boundary->refine_observation(scene, o);
}

const CircularSpecimen& BiaxialProtocol::specimen() const {
  static const CircularSpecimen none;
  const auto* c = dynamic_cast<const CircularBoundary*>(seq_.boundary.get());
  return c ? c->specimen() : none;
}

void BiaxialProtocol::report_inertial_number(const Scene& scene) {
  // Inertial number of the shear stage, I = rate d sqrt(rho / sigma0), with d the mean
  // area-equivalent grain diameter and rho the grain density (MiDi 2004; quasi-static below 1e-3).
  const auto& g = scene.grains;
  double dsum = 0.0, mass = 0.0, area = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    dsum += std::sqrt(4.0 * g.area[i] / M_PI);
    mass += g.mass[i];
    area += g.area[i];
  }
  const double sigma0 = seq_.sigma0;
  mean_diameter_ = g.size() ? dsum / static_cast<double>(g.size()) : 0.0;
  bulk_density_ = area > 0.0 ? mass / area : 0.0;
  inertial_number_ = shear_rate_ * mean_diameter_ * std::sqrt(bulk_density_ / sigma0);
  std::fprintf(stderr, "biaxial_protocol: inertial number of the shear stage I = %.3g (rate %.3g 1/s, d %.3g m, rho %.4g kg/m^3, sigma0 %.3g Pa)\n",
               inertial_number_, shear_rate_, mean_diameter_, bulk_density_, sigma0);
  if (inertial_number_ > 1e-3)
    std::fprintf(stderr, "biaxial_protocol: WARNING: I = %.3g > 1e-3, the shear is not quasi-static; lower shear_rate\n",
                 inertial_number_);
}

void BiaxialProtocol::setup(Scene& scene) {
  if (seq_.end_stage < start_stage_)
    throw InputError(scene.scene_file, "biaxial_protocol.end_stage",
                     std::string("end_stage = \"") + kStageNames[seq_.end_stage] + "\" comes before start_stage = \"" +
                         kStageNames[start_stage_] + "\": no stage would run");
  check_keys(scene);
  compact_->setup(scene, seq_, start_stage_);
  // The servo's stiffness estimate in a periodic cell reads the laws' axis sums (servo_stiffness).
  scene.axis_sums_requested = true;
  const bool fresh = seq_.stage < 0;
  seq_.boundary->setup(scene, fresh, start_stage_ != Compact);
  if (fresh && seq_.boundary->strain_reference_at_setup()) seq_.strain_reference = seq_.boundary->domain(scene);
  for (int k = Equilibrate; k <= Shear; ++k) stages_[k]->setup(scene, seq_, start_stage_);
  report_inertial_number(scene);
  if (fresh) enter(scene, start_stage_, "");
  // In force from the first step (or the first step after a resume): the laws run before this
  // engine sets it again. The laws are looked up here, once; each step sets their friction.
  laws_ = contact_models(scene);
  override_friction(laws_, stages_[friction_stage()]->mu);
}

bool BiaxialProtocol::current_stage(Protocol::Stage& out) const {
  if (seq_.stage < 0) return false;
  out = {kStageNames[seq_.stage], seq_.stage};
  return true;
}

bool BiaxialProtocol::strain_reference(Vec2& size) const {
  if (!(seq_.strain_reference.x > 0.0)) return false;
  size = seq_.strain_reference;
  return true;
}

void BiaxialProtocol::enter(Scene& scene, int stage, const std::string& reason_of_previous) {
  if (seq_.stage >= 0 && seq_.records[seq_.stage].end_step < 0) {
    StageRecord& r = seq_.records[seq_.stage];
    r.end_step = scene.step;
    r.end_reason = reason_of_previous;
  }
  seq_.stage = stage;
  seq_.stage_steps = 0;
  seq_.hold = 0;
  seq_.records[stage].start_step = scene.step;
  seq_.boundary->enter_stage(scene, stage);
  current().enter(seq_, scene);
}

void BiaxialProtocol::step(Scene& scene) {
  seq_.stage_end_tag.clear();
  if (seq_.pending_stage >= 0) {  // the previous step ended a stage: the next one starts now
    const int next = seq_.pending_stage;
    seq_.pending_stage = -1;
    enter(scene, next, seq_.pending_reason);
  }
  StepReading r;
  r.size = seq_.boundary->domain(scene);
  r.area = seq_.boundary->area(scene);
  r.s = seq_.boundary->controlled_stress(scene, r.area, seq_.rates);
  r.check = (seq_.stage_steps % check_interval_) == 0 && seq_.stage_steps > 0;
  if (r.check) seq_.last_unbalanced = unbalanced_ratio(scene);

  // The stage's criterion, on this step's forces. A stage whose criterion is met ends after this
  // step (its rates below are still its own) and the next starts with the next step, so the state
  // between the two steps is the stage's end: its snapshot, and a run --from it, continue exactly.
  BiaxialStage& stage = current();
  stage.check(seq_, scene, r);
  // The laws of the next step run before this engine: they use the friction of the stage that
  // step belongs to.
  override_friction(laws_, stages_[friction_stage()]->mu);

  // Strain rates of this step for this stage (its last step if it ended).
  if (stage.servo_controlled() && (seq_.stage_steps % stiffness_interval_ == 0 || !(seq_.servos.stiffness.x > 0.0)))
    seq_.servos.stiffness = seq_.boundary->servo_stiffness(scene);
  seq_.rates = stage.rates(seq_, scene, r);
  if (scene.stop_requested) seq_.rates = {0.0, 0.0};
  seq_.boundary->apply(scene, seq_.rates);
  ++seq_.stage_steps;
}

}  // namespace clump2d
