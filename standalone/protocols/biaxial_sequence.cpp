// BiaxialSequence: a stage's end, and the progress display.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "protocols/observables.hpp"
#include "protocols/biaxial_stage.hpp"

namespace clump2d {

void BiaxialSequence::finish(Scene& scene, double p, double area, const std::string& reason,
                             const std::string& failure) {
  StageRecord& r = records[stage];
  r.p_end = p;
  r.solid_fraction_end = boundary->solid_fraction(scene, area);
  r.unbalanced_end = unbalanced_ratio(scene);
  r.failure = failure;
  // This step is the stage's last: it ends with it (the snapshot after it is the stage's end).
  r.end_step = scene.step + 1;
  r.end_reason = reason;
  stage_end_tag = std::to_string(stage) + "_" + kBiaxialStageNames[stage];
  if (!failure.empty()) {
    // The later stages would run on a state that is not what they assume: stop here, with every
    // output written and the run marked invalid (invalid_reasons), instead of shearing for hours.
    scene.stop_requested = true;
    scene.stop_reason = std::string("biaxial_protocol: stage ") + kBiaxialStageNames[stage] + " failed";
    return;
  }
  if (stage == end_stage && stage < kShear) {
    // The last stage asked for: the state after this step is the run's result (its snapshot).
    scene.stop_requested = true;
    scene.stop_reason = std::string("biaxial_protocol: end_stage ") + kBiaxialStageNames[stage] + " reached";
    return;
  }
  if (stage < kShear) {
    pending_stage = stage + 1;
    pending_reason = reason;
  }
}

void BiaxialSequence::note_progress(const char* measure, double value, double target, double start, bool log) {
  if (progress_stage_ != stage) {
    progress_stage_ = stage;
    progress_first_ = std::isnan(start) ? value : start;
  }
  progress_measure_ = measure;
  progress_value_ = value;
  progress_target_ = target;
  progress_log_ = log;
}

Protocol::StageProgress BiaxialSequence::progress() const {
  Protocol::StageProgress p;
  p.staged = true;
  for (int k = stage - 1; k >= 0; --k)
    if (records[k].end_step >= 0) {
      p.last_end = records[k].end_reason;
      break;
    }
  if (progress_stage_ != stage || stage < 0) return p;
  char text[160];
  std::snprintf(text, sizeof text, "%s %.4g of %.4g", progress_measure_, progress_value_, progress_target_);
  p.measure = text;
  const double first = progress_first_, v = progress_value_, t = progress_target_;
  double f;
  if (progress_log_) f = v <= t ? 1.0 : (first > t && v > 0.0 ? std::log(first / v) / std::log(first / t) : 0.0);
  else f = t != first ? (v - first) / (t - first) : 1.0;
  p.fraction = std::isfinite(f) ? std::clamp(f, 0.0, 1.0) : std::numeric_limits<double>::quiet_NaN();
  return p;
}

}  // namespace clump2d
