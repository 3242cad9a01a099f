// biaxial_protocol: the seed paper's four-stage biaxial test (section 5) as one controller engine,
// a sequence of stages over a boundary:
//   0 compact      isotropic strain-controlled compaction (compact_stage.hpp);
//   1 equilibrate  zero strain rate until the unbalanced-force ratio is small (equilibrate_stage.hpp);
//   2 consolidate  both axes servo-controlled to sigma0 (consolidate_stage.hpp);
//   3 shear        a shear path (shear_paths.hpp): monotonic (shear_stage.hpp), constant volume, cyclic.
// The boundary (biaxial_boundary.hpp) applies the stages' strain rates and reads the stress: the
// periodic cell, the wall box, or the circular specimen's driven layer. Friction may differ per stage
// (<stage>_mu overrides every law's mu through ContactModel::override_friction). List it after the contact
// law and before damping and the integrator: it reads this step's contact forces and sets the
// motion of this step.
// YADE: PeriTriaxController / TriaxialStressController + a Python stage script;
// LIGGGHTS: fix deform (periodic) or fix wall/gran servo + run stages in the input script.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/contact_model.hpp"
#include "core/engine.hpp"
#include "protocols/protocol.hpp"
#include "protocols/biaxial_stage.hpp"
#include "protocols/circular_specimen.hpp"
#include "protocols/shear_stage.hpp"

namespace clump2d {

class CompactStage;
class ConsolidateStage;

// The circular specimen's default shear-stage rate limit of the lateral servo, in units of shear_rate.
constexpr double kCircularRateLimitOverAxialRate = 4.0;

class BiaxialProtocol final : public Engine, public Protocol {
 public:
  enum Stage { Compact = kCompact, Equilibrate = kEquilibrate, Consolidate = kConsolidate, Shear = kShear };
  static constexpr const char* const* kStageNames = kBiaxialStageNames;

  explicit BiaxialProtocol(ParamValues p);
  ~BiaxialProtocol() override;
  static std::vector<ParamSpec> param_specs();
  const char* type() const override { return "biaxial_protocol"; }
  void setup(Scene& scene) override;
  void step(Scene& scene) override;
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;
  std::string summary_json() const override;
  bool refine_observation(const Scene& scene, Observation& o) const override;
  std::vector<std::string> invalid_reasons() const override;
  std::string stage_end_tag() const override { return seq_.stage_end_tag; }
  StageProgress stage_progress() const override { return seq_.progress(); }
  bool has_shear_results() const override { return true; }
  bool current_stage(Protocol::Stage& out) const override;
  bool strain_reference(Vec2& size) const override;

  // For tests and the summary.
  int stage() const { return seq_.stage; }
  double inertial_number() const { return inertial_number_; }
  double servo_max_error() const { return shear_->lateral.max; }  // max |sigma_lateral/sigma0 - 1| in shear
  double servo_max_error_settled() const { return shear_->lateral.max_settled; }  // after the first 1 % of eps_a
  double servo_mean_error() const { return shear_->lateral.mean(); }
  const CircularSpecimen& specimen() const;         // boundary = "circular" only
  double lateral_rate_limit() const { return shear_->lateral_max_rate(); }  // 1/s, the shear's lateral servo
  bool circular() const { return circular_; }
  const ShearStage& shear_stage() const { return *shear_; }

 private:
  void enter(Scene& scene, int stage, const std::string& reason_of_previous);
  void check_keys(const Scene& scene) const;  // keys that only apply to another boundary or path
  void report_inertial_number(const Scene& scene);
  BiaxialStage& current() const { return *stages_[seq_.stage]; }
  int friction_stage() const { return seq_.pending_stage >= 0 ? seq_.pending_stage : seq_.stage; }

  bool circular_;
  int start_stage_;
  long long check_interval_, stiffness_interval_;
  double shear_rate_;
  BiaxialSequence seq_;
  std::unique_ptr<CompactStage> compact_;
  std::unique_ptr<BiaxialStage> equilibrate_;
  std::unique_ptr<ConsolidateStage> consolidate_;
  std::unique_ptr<ShearStage> shear_;
  BiaxialStage* stages_[4] = {nullptr, nullptr, nullptr, nullptr};

  // Derived at setup (not state).
  double mean_diameter_ = 0.0, bulk_density_ = 0.0, inertial_number_ = 0.0;
  std::vector<ContactModel*> laws_;  // the listed contact laws, whose friction a stage sets
};

}  // namespace clump2d
