// BiaxialProtocol: its state in checkpoints and stage-end states, and what it reports (validity,
// summary.json). The state's layout is a file format (state_io.hpp, version 7): the fields of the
// sequence, the servos and the monotonic shear stay in this order, the circular boundary's after
// them, and a shear path other than monotonic appends its own at the end.
#include "protocols/biaxial_protocol.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "core/state_io.hpp"
#include "protocols/compact_stage.hpp"
#include "protocols/consolidate_stage.hpp"

namespace clump2d {

void BiaxialProtocol::save_state(StateWriter& w) const {
  const LateralStressError& e = shear_->lateral;
  w.i64(seq_.stage);
  w.i64(seq_.pending_stage);
  w.str(seq_.pending_reason);
  w.f64(seq_.strain_reference.x);
  w.f64(seq_.strain_reference.y);
  w.i64(seq_.stage_steps);
  w.i64(seq_.hold);
  seq_.servos.x.save(w);
  seq_.servos.y.save(w);
  for (double v : {seq_.servos.stiffness.x, seq_.servos.stiffness.y, seq_.rates.x, seq_.rates.y, e.max, e.max_settled,
                   e.sum, e.sum_sq, seq_.last_unbalanced, shear_->start_solid_fraction})
    w.f64(v);
  seq_.boundary->save(w);
  w.i64(e.n);
  for (const StageRecord& r : seq_.records) {
    w.i64(r.start_step);
    w.i64(r.end_step);
    w.str(r.end_reason);
    w.f64(r.p_end);
    w.f64(r.solid_fraction_end);
    w.f64(r.unbalanced_end);
    w.str(r.failure);
  }
  shear_->save(w);
}

void BiaxialProtocol::load_state(StateReader& r) {
  // stage indexes the records and the stage names; the servo fields feed the step; the lateral error
  // sums decide validity (a NaN mean would pass lateral_stress_reason's test).
  constexpr std::int64_t kNoUpperBound = std::numeric_limits<std::int64_t>::max();
  LateralStressError& e = shear_->lateral;
  seq_.stage = static_cast<int>(r.i64_in(-1, Shear, "biaxial_protocol.stage"));
  seq_.pending_stage = static_cast<int>(r.i64_in(-1, Shear, "biaxial_protocol.pending_stage"));
  seq_.pending_reason = r.str();
  seq_.strain_reference.x = r.finite_f64("biaxial_protocol.strain_reference.x");
  seq_.strain_reference.y = r.finite_f64("biaxial_protocol.strain_reference.y");
  seq_.stage_steps = r.i64_in(0, kNoUpperBound, "biaxial_protocol.stage_steps");
  seq_.hold = r.i64_in(0, kNoUpperBound, "biaxial_protocol.hold");
  seq_.servos.x.load(r, "biaxial_protocol.servo_x");
  seq_.servos.y.load(r, "biaxial_protocol.servo_y");
  const std::pair<double*, const char*> fields[] = {  // Pa per unit strain, 1/s, relative errors
      {&seq_.servos.stiffness.x, "stiffness.x"}, {&seq_.servos.stiffness.y, "stiffness.y"},
      {&seq_.rates.x, "rate_x"},                 {&seq_.rates.y, "rate_y"},
      {&e.max, "lateral_error_max"},             {&e.max_settled, "lateral_error_max_settled"},
      {&e.sum, "lateral_error_sum"},             {&e.sum_sq, "lateral_error_sum_of_squares"}};
  for (const auto& [v, name] : fields) *v = r.finite_f64(std::string("biaxial_protocol.") + name);
  seq_.last_unbalanced = r.f64();  // reported, and read afresh at the next check
  shear_->start_solid_fraction = r.f64();
  seq_.boundary->load(r);
  e.n = r.i64_in(0, kNoUpperBound, "biaxial_protocol.lateral_error_count");
  for (StageRecord& rec : seq_.records) {
    // -1: not started / not ended; the step loop and the "did not finish" verdict read them.
    rec.start_step = r.i64_in(-1, kNoUpperBound, "biaxial_protocol.stage_record.start_step");
    rec.end_step = r.i64_in(-1, kNoUpperBound, "biaxial_protocol.stage_record.end_step");
    rec.end_reason = r.str();
    rec.p_end = r.f64();
    rec.solid_fraction_end = r.f64();
    rec.unbalanced_end = r.f64();
    rec.failure = r.str();
  }
  shear_->load(r);
  // The rate limit belongs to the stage, not to the checkpoint.
  const double limit = seq_.stage == Consolidate ? consolidate_->max_rate() : shear_->lateral_max_rate();
  seq_.servos.x.set_max_rate(limit);
  seq_.servos.y.set_max_rate(limit);
}

std::vector<std::string> BiaxialProtocol::invalid_reasons() const {
  std::vector<std::string> out;
  for (const StageRecord& r : seq_.records)
    if (!r.failure.empty()) out.push_back(r.failure);
  shear_->add_invalid_reasons(out);
  const int stage = seq_.stage;
  if (stage >= 0 && seq_.records[stage].failure.empty() && seq_.records[seq_.end_stage].end_step < 0)
    out.push_back(std::string("the protocol did not finish: stage ") + kStageNames[stage] + " (from step " +
                  std::to_string(seq_.records[stage].start_step) + ") was still running when the run ended");
  return out;
}

std::string BiaxialProtocol::summary_json() const {
  nlohmann::ordered_json j;
  j["boundary"] = seq_.boundary->name();
  if (circular_) {
    const CircularSpecimen& sp = specimen();
    j["circular_radius_m"] = sp.radius;
    j["circular_d_max_m"] = sp.d_max;
    j["circular_layer_grains"] = sp.layer_grains;
    j["circular_measure_radius_m"] = sp.measure_radius();
  }
  j["sigma0_Pa"] = seq_.sigma0;
  j["shear_rate_per_s"] = shear_rate_;
  j["mean_grain_diameter_m"] = mean_diameter_;
  j["inertial_number"] = inertial_number_;
  j["inertial_number_ok"] = inertial_number_ <= 1e-3;
  j["final_stage"] = kStageNames[seq_.stage < 0 ? 0 : seq_.stage];
  j["solid_fraction_at_shear_start"] = shear_->start_solid_fraction;
  const LateralStressError& e = shear_->lateral;
  if (e.n > 0) {
    j["servo_max_rel_error_shear"] = e.max;
    j["servo_max_rel_error_shear_after_1pct"] = e.max_settled;
    j["servo_mean_rel_error_shear"] = e.mean();
    j["servo_rms_rel_error_shear"] = std::sqrt(e.sum_sq / static_cast<double>(e.n));
  }
  nlohmann::ordered_json stages = nlohmann::ordered_json::array();
  for (int i = 0; i < 4; ++i) {
    const StageRecord& r = seq_.records[i];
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
      if (seq_.boundary->has_volume() && r.solid_fraction_end > 0.0)
        s["volume_end_m2"] = compact_->solids_area() / r.solid_fraction_end;
      s["unbalanced_end"] = r.unbalanced_end;
    }
    stages.push_back(s);
  }
  j["stages"] = stages;
  shear_->summarize(j);
  return j.dump();
}

}  // namespace clump2d
