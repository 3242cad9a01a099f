#include "protocols/cyclic_shear.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/input_error.hpp"
#include "core/state_io.hpp"

namespace clump2d {

std::vector<ParamSpec> CyclicShear::keys() {
  return {optional_number("cyclic_amplitude", "-", 0.0, 0.5,
                          "shear_path = \"cyclic\": axial strain amplitude (log, from the start of shear) of the "
                          "strain-controlled cycles 0 -> +a -> -a -> 0 at shear_rate (absent = 0.01)"),
          optional_number("cyclic_cycles", "-", 1.0, 1e6,
                          "shear_path = \"cyclic\": number of cycles, a whole number (absent = 3); shear_strain does "
                          "not apply")};
}

std::unique_ptr<ShearStage> CyclicShear::make(const ParamValues& p, double lateral_max_rate) {
  return std::make_unique<CyclicShear>(p, lateral_max_rate);
}

CyclicShear::CyclicShear(const ParamValues& p, double lateral_max_rate)
    : ShearStage(p, lateral_max_rate),
      amplitude_(p.given("cyclic_amplitude") ? p.number("cyclic_amplitude") : 0.01),
      cycles_(p.given("cyclic_cycles") ? p.number("cyclic_cycles") : 3.0) {}

void CyclicShear::setup(const Scene& scene, const BiaxialSequence& /*seq*/, int /*start_stage*/) {
  if (!(amplitude_ > 0.0))
    throw InputError(scene.scene_file, "biaxial_protocol.cyclic_amplitude",
                     "must be positive: a cycle of amplitude 0 never reverses");
  if (cycles_ != std::floor(cycles_))
    throw InputError(scene.scene_file, "biaxial_protocol.cyclic_cycles", "must be a whole number of cycles");
}

void CyclicShear::enter(BiaxialSequence& seq, Scene& scene) {
  ShearStage::enter(seq, scene);
  direction_ = 1;
  area0_ = seq.boundary->area(scene);
  points_.clear();
}

void CyclicShear::check(BiaxialSequence& seq, Scene& scene, const StepReading& r) {
  const double eps_a = axial_strain(seq, r);
  const double reversals = static_cast<double>(points_.size());
  seq.note_progress("reversal", reversals, 2.0 * cycles_, 0.0);
  auto point = [&] {
    return Point{eps_a, 0.5 * (r.s.yy - r.s.xx), area0_ > 0.0 ? r.area / area0_ - 1.0 : 0.0};
  };
  const bool all_reversed = reversals >= 2.0 * cycles_;
  if (all_reversed && eps_a >= 0.0 && !scene.stop_requested) {
    points_.push_back(point());
    end_shear(seq, scene, r, "cyclic_cycles done", "biaxial_protocol: cyclic_cycles done");
  } else if (!all_reversed && direction_ * eps_a >= amplitude_) {
    points_.push_back(point());
    direction_ = -direction_;
  }
  // Servo error of the lateral stress, per step: the monotonic path's criterion.
  if (seq.stage_steps > 0) lateral.add(std::fabs(r.s.xx / seq.sigma0 - 1.0), std::fabs(eps_a));
}

Vec2 CyclicShear::rates(BiaxialSequence& seq, Scene& scene, const StepReading& r) {
  return {lateral_servo_rate(seq, scene, r), direction_ * shear_rate_};
}

void CyclicShear::save(StateWriter& w) const {
  w.i64(direction_);
  w.f64(area0_);
  w.i64(static_cast<std::int64_t>(points_.size()));
  for (const Point& p : points_) {
    w.f64(p.eps_a);
    w.f64(p.q);
    w.f64(p.eps_v);
  }
}

void CyclicShear::load(StateReader& r) {
  direction_ = r.i64_in(-1, 1, "biaxial_protocol.cyclic.direction") < 0 ? -1 : 1;
  area0_ = r.finite_f64("biaxial_protocol.cyclic.area0");
  // At most 2 cycles_ reversals and the end.
  const auto n = r.i64_in(0, static_cast<std::int64_t>(2.0 * cycles_) + 1, "biaxial_protocol.cyclic.points");
  points_.assign(static_cast<std::size_t>(n), Point{});
  for (Point& p : points_) {
    p.eps_a = r.f64();
    p.q = r.f64();
    p.eps_v = r.f64();
  }
}

void CyclicShear::summarize(nlohmann::ordered_json& j) const {
  nlohmann::ordered_json c;
  c["amplitude"] = amplitude_;
  c["cycles"] = cycles_;
  c["reversals"] = nlohmann::ordered_json::array();
  for (const Point& p : points_) c["reversals"].push_back({{"eps_a", p.eps_a}, {"q_Pa", p.q}, {"eps_v", p.eps_v}});
  j["cyclic"] = c;
}

}  // namespace clump2d
