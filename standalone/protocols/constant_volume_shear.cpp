#include "protocols/constant_volume_shear.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/input_error.hpp"
#include "protocols/observables.hpp"
#include "core/state_io.hpp"

namespace clump2d {

namespace {
// Relative; the rate below holds the area to round-off (~1e-15 per step in a cell, a little more
// in a box whose walls integrate their own positions), so a looser tolerance flags a driving bug,
// not noise.
constexpr double kDefaultAreaTolerance = 1e-6;
}  // namespace

std::vector<ParamSpec> ConstantVolumeShear::keys() {
  return {optional_number("constant_volume_tolerance", "-", 0.0, 1.0,
                          "shear_path = \"constant_volume\": largest |A/A0 - 1| of the cell or box area over the shear "
                          "(A0 at its start) for a valid result (absent = 1e-6)")};
}

std::unique_ptr<ShearStage> ConstantVolumeShear::make(const ParamValues& p, double lateral_max_rate) {
  return std::make_unique<ConstantVolumeShear>(p, lateral_max_rate);
}

ConstantVolumeShear::ConstantVolumeShear(const ParamValues& p, double lateral_max_rate)
    : ShearStage(p, lateral_max_rate),
      tolerance_(p.given("constant_volume_tolerance") ? p.number("constant_volume_tolerance") : kDefaultAreaTolerance) {}

void ConstantVolumeShear::setup(const Scene& scene, const BiaxialSequence& seq, int /*start_stage*/) {
  if (!seq.boundary->has_volume())
    throw InputError(scene.scene_file, "biaxial_protocol.shear_path",
                     "shear_path = \"constant_volume\" holds the area of a closed cell or box; the circular specimen's "
                     "driven layer is a ring of grains the interior flows between, with no area to hold: use "
                     "boundary = \"periodic\" or \"walls\"");
}

void ConstantVolumeShear::enter(BiaxialSequence& seq, Scene& scene) {
  ShearStage::enter(seq, scene);
  area0_ = seq.boundary->area(scene);
  area_max_dev_ = 0.0;
  points_ = 0;
}

void ConstantVolumeShear::check(BiaxialSequence& seq, Scene& scene, const StepReading& r) {
  const double eps_a = axial_strain(seq, r);
  seq.note_progress("eps_a", eps_a, shear_strain_, 0.0);
  if (area0_ > 0.0) area_max_dev_ = std::max(area_max_dev_, std::fabs(r.area / area0_ - 1.0));
  double s1, s3;
  principal(r.s.xx, r.s.yy, r.s.xy, s1, s3);
  p_ = 0.5 * (s1 + s3);
  q_ = 0.5 * (s1 - s3);
  sin_phi_ = p_ > 0.0 ? q_ / p_ : 0.0;
  if (points_ == 0) p_start_ = p_;
  sin_phi_max_ = std::max(sin_phi_max_, sin_phi_);
  ++points_;
  if (eps_a >= shear_strain_ && !scene.stop_requested)
    end_shear(seq, scene, r, "axial strain reached shear_strain", "biaxial_protocol: eps_a reached shear_strain");
}

Vec2 ConstantVolumeShear::rates(BiaxialSequence& /*seq*/, Scene& scene, const StepReading& r) {
  // The boundary maps a rate pair to the area A (1 - rate_x dt)(1 - rate_y dt) after the step (the
  // cell's det (I + L dt) H, or each wall pair moving by rate size dt / 2): the lateral rate that
  // brings it back to A0 also removes the round-off of the previous steps.
  const double dt = scene.dt;
  const double axial = shear_rate_;
  const double lateral_rate = r.area > 0.0 ? (1.0 - area0_ / (r.area * (1.0 - axial * dt))) / dt : 0.0;
  return {lateral_rate, axial};
}

void ConstantVolumeShear::save(StateWriter& w) const {
  for (double v : {area0_, area_max_dev_, p_start_, p_, q_, sin_phi_, sin_phi_max_}) w.f64(v);
  w.i64(points_);
}

void ConstantVolumeShear::load(StateReader& r) {
  area0_ = r.finite_f64("biaxial_protocol.constant_volume.area0");
  area_max_dev_ = r.finite_f64("biaxial_protocol.constant_volume.area_max_rel_dev");
  p_start_ = r.finite_f64("biaxial_protocol.constant_volume.p_start");
  p_ = r.finite_f64("biaxial_protocol.constant_volume.p");
  q_ = r.finite_f64("biaxial_protocol.constant_volume.q");
  sin_phi_ = r.finite_f64("biaxial_protocol.constant_volume.sin_phi");
  sin_phi_max_ = r.finite_f64("biaxial_protocol.constant_volume.sin_phi_max");
  points_ = r.i64_in(0, std::numeric_limits<std::int64_t>::max(), "biaxial_protocol.constant_volume.points");
}

void ConstantVolumeShear::summarize(nlohmann::ordered_json& j) const {
  if (points_ == 0) return;  // the shear did not start
  nlohmann::ordered_json c;
  c["area_m2"] = area0_;
  c["area_max_rel_deviation"] = area_max_dev_;
  c["area_tolerance"] = tolerance_;
  c["p_start_Pa"] = p_start_;
  c["p_end_Pa"] = p_;
  c["delta_p_Pa"] = p_ - p_start_;
  c["q_end_Pa"] = q_;
  c["sin_phi_end"] = sin_phi_;
  c["sin_phi_max"] = sin_phi_max_;
  j["constant_volume"] = c;
}

void ConstantVolumeShear::add_invalid_reasons(std::vector<std::string>& out) const {
  if (area_max_dev_ <= tolerance_) return;  // a NaN deviation is no pass
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "stage shear did not hold the area: max |A/A0 - 1| = %.3g against constant_volume_tolerance = %.3g "
                "(A0 = %.6g m^2): not a constant-volume test", area_max_dev_, tolerance_, area0_);
  out.push_back(buf);
}

}  // namespace clump2d
