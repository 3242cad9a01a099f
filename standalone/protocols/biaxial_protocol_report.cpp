// BiaxialProtocol: its state in checkpoints and stage-end states, and what it reports (validity,
// summary.json).
#include "protocols/biaxial_protocol.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "core/state_io.hpp"

namespace clump2d {

void BiaxialProtocol::save_state(StateWriter& w) const {
  w.i64(stage_);
  w.i64(pending_stage_);
  w.str(pending_reason_);
  w.f64(strain_reference_.x);
  w.f64(strain_reference_.y);
  w.i64(stage_steps_);
  w.i64(hold_);
  servo_x_.save(w);
  servo_y_.save(w);
  for (double v : {stiffness_.x, stiffness_.y, rate_x_, rate_y_, err_max_, err_max_settled_, err_sum_, err_sq_,
                   last_unbalanced_, shear_start_solid_fraction_})
    w.f64(v);
  if (circular_) {
    specimen_.save(w);
    circ_servo_.save(w);
  }
  w.i64(err_n_);
  for (const StageRecord& r : records_) {
    w.i64(r.start_step);
    w.i64(r.end_step);
    w.str(r.end_reason);
    w.f64(r.p_end);
    w.f64(r.solid_fraction_end);
    w.f64(r.unbalanced_end);
    w.str(r.failure);
  }
}

void BiaxialProtocol::load_state(StateReader& r) {
  // stage_ indexes records_ and kStageNames; the servo fields feed the step; the lateral error sums
  // decide validity (a NaN mean would pass lateral_stress_reason's test).
  constexpr std::int64_t kNoUpperBound = std::numeric_limits<std::int64_t>::max();
  stage_ = static_cast<int>(r.i64_in(-1, Shear, "biaxial_protocol.stage"));
  pending_stage_ = static_cast<int>(r.i64_in(-1, Shear, "biaxial_protocol.pending_stage"));
  pending_reason_ = r.str();
  strain_reference_.x = r.finite_f64("biaxial_protocol.strain_reference.x");
  strain_reference_.y = r.finite_f64("biaxial_protocol.strain_reference.y");
  stage_steps_ = r.i64_in(0, kNoUpperBound, "biaxial_protocol.stage_steps");
  hold_ = r.i64_in(0, kNoUpperBound, "biaxial_protocol.hold");
  servo_x_.load(r, "biaxial_protocol.servo_x");
  servo_y_.load(r, "biaxial_protocol.servo_y");
  const std::pair<double*, const char*> fields[] = {  // Pa per unit strain, 1/s, relative errors
      {&stiffness_.x, "stiffness.x"}, {&stiffness_.y, "stiffness.y"},         {&rate_x_, "rate_x"},
      {&rate_y_, "rate_y"},           {&err_max_, "lateral_error_max"},        {&err_max_settled_, "lateral_error_max_settled"},
      {&err_sum_, "lateral_error_sum"}, {&err_sq_, "lateral_error_sum_of_squares"}};
  for (const auto& [v, name] : fields) *v = r.finite_f64(std::string("biaxial_protocol.") + name);
  last_unbalanced_ = r.f64();  // reported, and read afresh at the next check
  shear_start_solid_fraction_ = r.f64();
  if (circular_) {
    specimen_.load(r);
    circ_servo_.load(r);
  }
  err_n_ = r.i64_in(0, kNoUpperBound, "biaxial_protocol.lateral_error_count");
  for (StageRecord& rec : records_) {
    // -1: not started / not ended; the step loop and the "did not finish" verdict read them.
    rec.start_step = r.i64_in(-1, kNoUpperBound, "biaxial_protocol.stage_record.start_step");
    rec.end_step = r.i64_in(-1, kNoUpperBound, "biaxial_protocol.stage_record.end_step");
    rec.end_reason = r.str();
    rec.p_end = r.f64();
    rec.solid_fraction_end = r.f64();
    rec.unbalanced_end = r.f64();
    rec.failure = r.str();
  }
  // The rate limit belongs to the stage, not to the checkpoint.
  const double limit = stage_ == Consolidate ? cons_max_rate_ : shear_max_rate_;
  servo_x_.set_max_rate(limit);
  servo_y_.set_max_rate(limit);
}

std::string lateral_stress_reason(double mean_rel_error, double max_rel_error) {
  if (!(mean_rel_error > kLateralStressTolerance)) return {};
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "stage shear did not hold the lateral stress: mean |s_lateral/sigma0 - 1| = %.1f %% (max %.0f %%) "
                "against a tolerance of %.0f %%: not a constant-sigma3 test",
                100.0 * mean_rel_error, 100.0 * max_rel_error, 100.0 * kLateralStressTolerance);
  return buf;
}

std::vector<std::string> BiaxialProtocol::invalid_reasons() const {
  std::vector<std::string> out;
  for (const StageRecord& r : records_)
    if (!r.failure.empty()) out.push_back(r.failure);
  if (err_n_ > 0) {
    const std::string why = lateral_stress_reason(err_sum_ / static_cast<double>(err_n_), err_max_);
    if (!why.empty()) out.push_back(why);
  }
  if (stage_ >= 0 && records_[stage_].failure.empty() && records_[end_stage_].end_step < 0)
    out.push_back(std::string("the protocol did not finish: stage ") + kStageNames[stage_] + " (from step " +
                  std::to_string(records_[stage_].start_step) + ") was still running when the run ended");
  return out;
}

std::string BiaxialProtocol::summary_json() const {
  nlohmann::ordered_json j;
  j["boundary"] = periodic_ ? "periodic" : (circular_ ? "circular" : "walls");
  if (circular_) {
    j["circular_radius_m"] = specimen_.radius;
    j["circular_d_max_m"] = specimen_.d_max;
    j["circular_layer_grains"] = specimen_.layer_grains;
    j["circular_measure_radius_m"] = specimen_.measure_radius();
  }
  j["sigma0_Pa"] = sigma0_;
  j["shear_rate_per_s"] = shear_rate_;
  j["mean_grain_diameter_m"] = mean_diameter_;
  j["inertial_number"] = inertial_number_;
  j["inertial_number_ok"] = inertial_number_ <= 1e-3;
  j["final_stage"] = kStageNames[stage_ < 0 ? 0 : stage_];
  j["solid_fraction_at_shear_start"] = shear_start_solid_fraction_;
  if (err_n_ > 0) {
    j["servo_max_rel_error_shear"] = err_max_;
    j["servo_max_rel_error_shear_after_1pct"] = err_max_settled_;
    j["servo_mean_rel_error_shear"] = err_sum_ / static_cast<double>(err_n_);
    j["servo_rms_rel_error_shear"] = std::sqrt(err_sq_ / static_cast<double>(err_n_));
  }
  nlohmann::ordered_json stages = nlohmann::ordered_json::array();
  for (int i = 0; i < 4; ++i) {
    const StageRecord& r = records_[i];
    if (r.start_step < 0) continue;
    nlohmann::ordered_json s;
    s["name"] = kStageNames[i];
    s["start_step"] = r.start_step;
    if (r.end_step >= 0) {
      s["end_step"] = r.end_step;
      s["end_reason"] = r.end_reason;
      s["criterion_met"] = r.failure.empty();
      s["p_end_Pa"] = r.p_end;
      s["solid_fraction_end"] = r.solid_fraction_end;
      // The cell's or box's area at the stage's end (m^2 per unit thickness): the grains' total
      // area over the solid fraction; what an equal-volume preparation of another series targets.
      if (!circular_ && r.solid_fraction_end > 0.0) s["volume_end_m2"] = solids_area_ / r.solid_fraction_end;
      s["unbalanced_end"] = r.unbalanced_end;
    }
    stages.push_back(s);
  }
  j["stages"] = stages;
  return j.dump();
}

}  // namespace clump2d
