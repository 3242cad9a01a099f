// biaxial_protocol: the seed paper's four-stage biaxial test (section 5) as one controller engine:
//   0 compact      isotropic strain-controlled compaction at compact_rate (1/s) until compact_steps
//                  steps, a mean stress compact_p (Pa) or a solid fraction compact_solid_fraction;
//   1 equilibrate  zero strain rate until the unbalanced-force ratio < equilibrate_unbalanced;
//   2 consolidate  both axes servo-controlled to the isotropic stress sigma0 (Pa) within
//                  consolidate_tolerance (and unbalanced < consolidate_unbalanced);
//   3 shear        lateral (x) stress held at sigma0 by the servo, axial (y) compression at
//                  shear_rate (1/s) until eps_a = shear_strain; strains count from the start of shear.
// Boundary "periodic": the engine sets the cell's velocity gradient L = diag(-rate_x, -rate_y)
// (grains follow affinely, the integrator works on fluctuations). Boundary "walls": the four
// frictionless walls left/right/bottom/top move symmetrically at rate * size / 2 (created around
// the grains when the scene gives none). Boundary "circular" (the seed paper's circular specimens;
// open domain, no cell, no walls): the outer layer of grains (centroid beyond R - circular_layer
// d_max) has x, y blocked and moves with v = L (x - c), L = diag(-rate_x, -rate_y); the interior is
// free; the servo and the outputs read the Love average over an interior measurement circle
// (standalone/protocols/circular_specimen.hpp). The layer is selected when compaction ends: a layer
// driven affinely from the loose state jams against itself (neighbours of the random packing
// overlap without end), so compaction uses a frictionless circle shrinking with the field instead
// (a velocity constraint on the grains that reach it), and the dense outer layer is driven after. Friction may differ per stage (<stage>_mu overrides every
// law's mu through Engine::override_friction). List it after the contact law and before damping
// and the integrator: it reads this step's contact forces and sets the motion of this step.
// YADE: PeriTriaxController / TriaxialStressController + a Python stage script;
// LIGGGHTS: fix deform (periodic) or fix wall/gran servo + run stages in the input script.
#pragma once

#include <string>
#include <vector>

#include "core/engine.hpp"
#include "protocols/biaxial_measure.hpp"
#include "protocols/circular_servo.hpp"
#include "protocols/circular_specimen.hpp"
#include "protocols/stress_servo.hpp"

namespace clump2d {

// A shear is a constant-sigma3 test only while the lateral stress is held: a mean |s_lateral/sigma0 - 1|
// over the shear stage above this is another test (docs/shape_study.md: every periodic run < 0.1 %, a
// circular servo in a bang-bang cycle 26-47 %). A stated round number.
constexpr double kLateralStressTolerance = 0.10;

// Why a shear whose lateral stress deviated by mean_rel_error on average (max_rel_error at most, both
// |s_lateral/sigma0 - 1|) is not a constant-sigma3 result, one sentence for invalid_reasons; empty
// within the tolerance. The native protocol's check; the YADE and LIGGGHTS drivers call it through
// the Python module.
std::string lateral_stress_reason(double mean_rel_error, double max_rel_error);

// The circular specimen's default shear-stage rate limit of the lateral servo, in units of shear_rate.
constexpr double kCircularRateLimitOverAxialRate = 4.0;

class BiaxialProtocol final : public Engine {
 public:
  enum Stage { Compact = 0, Equilibrate = 1, Consolidate = 2, Shear = 3 };
  static constexpr const char* kStageNames[4] = {"compact", "equilibrate", "consolidate", "shear"};

  explicit BiaxialProtocol(ParamValues p);
  static std::vector<ParamSpec> param_specs();
  const char* type() const override { return "biaxial_protocol"; }
  void setup(Scene& scene) override;
  void step(Scene& scene) override;
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;
  std::string summary_json() const override;
  bool refine_observation(const Scene& scene, Observation& o) const override;
  std::vector<std::string> invalid_reasons() const override;
  std::string stage_end_tag() const override { return stage_end_tag_; }
  StageProgress stage_progress() const override;
  bool has_shear_results() const override { return true; }
  bool current_stage(Engine::Stage& out) const override;
  bool strain_reference(Vec2& size) const override;

  // For tests and the summary.
  int stage() const { return stage_; }
  double inertial_number() const { return inertial_number_; }
  double servo_max_error() const { return err_max_; }           // max |sigma_lateral/sigma0 - 1| in shear
  double servo_max_error_settled() const { return err_max_settled_; }  // same after the first 1 % of eps_a
  double servo_mean_error() const { return err_n_ > 0 ? err_sum_ / static_cast<double>(err_n_) : 0.0; }
  const CircularSpecimen& specimen() const { return specimen_; }  // boundary = "circular" only
  double lateral_rate_limit() const { return shear_max_rate_; }  // 1/s, the shear stage's lateral servo limit
  bool circular() const { return circular_; }

 private:
  struct StageRecord {
    long long start_step = -1, end_step = -1;
    std::string end_reason;
    double p_end = 0, solid_fraction_end = 0, unbalanced_end = 0;
    std::string failure;  // why the stage did not end on its criterion ("" = it did)
  };
  // Ends the current stage after this step (its last), on `reason`; `failure` says why that is
  // not its criterion (a cap, a degenerate state), "" if it is. The next stage starts next step.
  // p: the mean stress the stage's criterion read (Pa), recorded as its end stress. A failed stage
  // stops the run.
  void finish_stage(Scene& scene, double p, double area, const std::string& reason, const std::string& failure);
  // The progress display's reading of this step: `value` of the stage's measure against `target`.
  // The fraction runs from `start` (a measure that starts at 0: a strain, the compaction stress, a
  // step count), or from the stage's first reading when `start` is NaN; `log`: on a log scale, for
  // the unbalanced ratio falling by decades.
  void note_progress(const char* measure, double value, double target, double start, bool log = false);
  void enter(Scene& scene, int stage, const std::string& reason_of_previous);
  void apply_rates(Scene& scene);
  Stress2 controlled_stress(const Scene& scene, double area) const;
  double compaction_stress(const Scene& scene, double area) const;  // Pa, mean Love stress of the grains
  double solid_fraction(const Scene& scene, double area) const;
  Vec2 domain(const Scene& scene) const;  // width, height (m) of the cell, box or driven specimen

  // Settings.
  bool periodic_;
  bool circular_;
  double circ_layer_, circ_margin_, circ_servo_time_;
  int start_stage_;
  int end_stage_;  // the last stage: the run stops when it ends on its criterion
  long long check_interval_, stiffness_interval_;
  double compact_rate_, compact_p_, compact_sf_;
  // Equal-volume stage 1 (compact_volume > 0): the target area of the cell or box (m^2 per unit
  // thickness), the braking stress (Pa) at which the series is taken to jam looser than the
  // target, and the grains' total area (m^2, constant: rigid clumps), set at setup.
  double compact_volume_, compact_p_max_, solids_area_ = 0.0;
  // Stage 1's strain rate (1/s) towards compact_volume: slowed by the mean stress, and cut on the
  // step that lands on the volume.
  double volume_approach_rate(double area, double p, double dt) const;
  // Stage 1's criterion with compact_volume: landed on it, jammed at compact_p_max, or capped.
  void compact_to_volume(Scene& scene, double p, double area);
  // Checks the compaction keys against each other and the boundary; the grains' total area.
  void setup_compaction(const Scene& scene);
  static constexpr double kVolumeLandingTolerance = 1e-9;  // relative; the test asks 1e-6 across series
  long long compact_steps_;
  double eq_unbalanced_;
  long long eq_steps_;
  double sigma0_, cons_tol_, cons_unbalanced_;
  long long cons_steps_, cons_hold_;
  double cons_max_rate_, shear_max_rate_ = 0.0;
  double shear_rate_, shear_strain_;
  double mu_[4];  // per stage, < 0 = the law's own mu
  bool kinetic_;
  bool wall_control_;  // walls: servo on the wall stress (true) or on the Love stress
  bool allow_unjammed_;  // equilibrate may end unjammed (coordination below 1) without invalidating the run

  // State (checkpointed).
  int stage_ = -1;
  int pending_stage_ = -1;        // the stage that starts with the next step (-1: none)
  // Where the strain columns count from (m): the domain at the start of shear (or the circular
  // specimen's at setup); zero until then (the runner's initial_domain applies).
  Vec2 strain_reference_{0.0, 0.0};
  std::string pending_reason_;    // why the previous one ended
  std::string stage_end_tag_;     // set in the step a stage ended, cleared the next step
  // The progress display's last reading (not saved: a resumed run reads again from its restart).
  const char* progress_measure_ = "";
  double progress_value_ = 0.0, progress_target_ = 0.0, progress_first_ = 0.0;
  bool progress_log_ = false;
  int progress_stage_ = -1;
  long long stage_steps_ = 0;
  long long hold_ = 0;
  StressServo servo_x_, servo_y_;
  Vec2 stiffness_{0.0, 0.0};
  double rate_x_ = 0.0, rate_y_ = 0.0;
  double err_max_ = 0.0, err_max_settled_ = 0.0, err_sum_ = 0.0, err_sq_ = 0.0;
  long long err_n_ = 0;
  double last_unbalanced_ = 0.0;
  StageRecord records_[4];
  double shear_start_solid_fraction_ = 0.0;
  CircularSpecimen specimen_;
  CircularServo circ_servo_;
  std::vector<double> bounding_radius_;  // circular: per grain, m (derived at setup)

  // Derived at setup (not state).
  WallBox box_;
  double mean_diameter_ = 0.0, bulk_density_ = 0.0, inertial_number_ = 0.0;
};

}  // namespace clump2d
