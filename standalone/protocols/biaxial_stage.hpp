// The stages of a biaxial test and what they share. A stage (compact, equilibrate, consolidate,
// shear or another shear path) owns its criterion, its rates and its own state; the sequence
// (BiaxialSequence, the protocol's shared state) records when each stage started and ended and why,
// starts the next one, and holds what several stages use: the boundary, the axis servos, the strain
// reference, the step count of the stage. How to add a shear path: standalone/protocols/README.md.
#pragma once

#include <limits>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/engine.hpp"
#include "protocols/protocol.hpp"
#include "protocols/biaxial_boundary.hpp"

namespace clump2d {

enum BiaxialStageIndex { kCompact = 0, kEquilibrate = 1, kConsolidate = 2, kShear = 3 };
inline constexpr const char* kBiaxialStageNames[4] = {"compact", "equilibrate", "consolidate", "shear"};

// note_progress: the fraction counts from the stage's first reading.
inline constexpr double kFromFirstReading = std::numeric_limits<double>::quiet_NaN();

struct StageRecord {
  long long start_step = -1, end_step = -1;
  std::string end_reason;
  double p_end = 0, solid_fraction_end = 0, unbalanced_end = 0;
  std::string failure;  // why the stage did not end on its criterion ("" = it did)
};

// This step's reading of the boundary, taken once before the criterion.
struct StepReading {
  Vec2 size{0.0, 0.0};  // m, the boundary's domain
  double area = 0.0;    // m^2
  Stress2 s;            // Pa, the boundary's controlled stress
  bool check = false;   // a check step (every check_interval steps of the stage): unbalanced read
};

// The sequence's shared state (checkpointed by the protocol, biaxial_protocol_report.cpp).
struct BiaxialSequence {
  BiaxialSequence() = default;
  BiaxialSequence(const BiaxialSequence&) = delete;
  BiaxialSequence& operator=(const BiaxialSequence&) = delete;

  // Settings.
  double sigma0 = 0.0;  // Pa
  int end_stage = kShear;

  std::unique_ptr<BiaxialBoundary> boundary;
  AxisServos servos;
  int stage = -1;
  int pending_stage = -1;        // the stage that starts with the next step (-1: none)
  std::string pending_reason;    // why the previous one ended
  std::string stage_end_tag;     // set in the step a stage ended, cleared the next step
  // Where the strain columns count from (m): the domain at the start of shear (or the circular
  // specimen's at setup); zero until then (the runner's initial_domain applies).
  Vec2 strain_reference{0.0, 0.0};
  long long stage_steps = 0;  // steps of the current stage so far
  long long hold = 0;         // consecutive checks the current stage's criterion has met
  Vec2 rates{0.0, 0.0};       // 1/s, compression positive, this step
  double last_unbalanced = 0.0;
  StageRecord records[4];

  // Ends the current stage after this step (its last), on `reason`; `failure` says why that is not
  // its criterion (a cap, a degenerate state), "" if it is. The next stage starts next step. p: the
  // mean stress the criterion read (Pa), recorded as its end stress. A failed stage stops the run.
  void finish(Scene& scene, double p, double area, const std::string& reason, const std::string& failure);
  // The progress display's reading of this step: `value` of the stage's measure against `target`,
  // from `start` (NaN: from the stage's first reading); `log` for the unbalanced ratio's decades.
  void note_progress(const char* measure, double value, double target, double start, bool log = false);
  Protocol::StageProgress progress() const;
  bool ending() const { return pending_stage >= 0; }

 private:
  // The progress display's last reading (not saved: a resumed run reads again from its restart).
  const char* progress_measure_ = "";
  double progress_value_ = 0.0, progress_target_ = 0.0, progress_first_ = 0.0;
  bool progress_log_ = false;
  int progress_stage_ = -1;
};

class BiaxialStage {
 public:
  virtual ~BiaxialStage() = default;
  // Checks the stage's keys against the scene and the boundary (InputError naming the key).
  virtual void setup(const Scene& /*scene*/, const BiaxialSequence& /*seq*/, int /*start_stage*/) {}
  virtual void enter(BiaxialSequence& /*seq*/, Scene& /*scene*/) {}
  // The criterion on this step's forces: ends the stage through seq.finish.
  virtual void check(BiaxialSequence& seq, Scene& scene, const StepReading& r) = 0;
  // The stage reads the servos' stiffness estimate (refreshed every stiffness_interval steps).
  virtual bool servo_controlled() const { return false; }
  // This step's rates (1/s, compression positive; x lateral, y axial).
  virtual Vec2 rates(BiaxialSequence& seq, Scene& scene, const StepReading& r) = 0;
  // What a path adds to the protocol's state, summary.json and validity (nothing for the four
  // stages of the monotonic test, whose layout is the protocol's).
  virtual void save(StateWriter& /*w*/) const {}
  virtual void load(StateReader& /*r*/) {}
  virtual void summarize(nlohmann::ordered_json& /*j*/) const {}
  virtual void add_invalid_reasons(std::vector<std::string>& /*out*/) const {}

  double mu = -1.0;  // the stage's friction, < 0 = the law's own
};

}  // namespace clump2d
