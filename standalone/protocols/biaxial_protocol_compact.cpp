// BiaxialProtocol, stage 1 and its density measure: the compaction keys checked together, the
// solid fraction, and stage 1 to a volume (compact_volume), the equal-volume preparation that brings
// every series of one assembly to the same cell or box area, as the seed paper's fixed compaction
// strain does (section 4: "a strain rate equal to 0.005 in 500,000 cycles").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "protocols/biaxial_protocol.hpp"

#include "core/input_error.hpp"
#include "core/observables.hpp"
#include "core/scene.hpp"

namespace clump2d {

namespace {
constexpr double kFirst = std::numeric_limits<double>::quiet_NaN();  // note_progress: from the first reading
}  // namespace

void BiaxialProtocol::setup_compaction(const Scene& scene) {
  if (compact_volume_ >= 0.0) {
    const char* clash = compact_p_ >= 0.0 ? "compact_p" : (compact_sf_ >= 0.0 ? "compact_solid_fraction" : nullptr);
    if (clash)
      throw InputError(scene.scene_file, "biaxial_protocol.compact_volume",
                       std::string("stage 1 has one criterion: compact_volume and ") + clash + " are both set");
    if (circular_)
      throw InputError(scene.scene_file, "biaxial_protocol.compact_volume",
                       "the circular specimen has no cell or box to bring to a volume (its measured solid fraction is "
                       "an interior one); use compact_p, or boundary = \"periodic\" or \"walls\"");
    if (!(compact_volume_ > 0.0))
      throw InputError(scene.scene_file, "biaxial_protocol.compact_volume", "must be positive (m^2 per unit thickness)");
    if (params_.given("compact_p_max") && !(compact_p_max_ > 0.0))
      throw InputError(scene.scene_file, "biaxial_protocol.compact_p_max",
                       "must be positive (Pa): at 0 every packing, even a gas at zero stress, would count as jammed");
  } else if (params_.given("compact_p_max")) {
    throw InputError(scene.scene_file, "biaxial_protocol.compact_p_max",
                     "applies to the equal-volume stage 1 only: set compact_volume, or drop compact_p_max");
  }
  solids_area_ = 0.0;
  for (double a : scene.grains.area) solids_area_ += a;
  // The grains alone fill the target (rigid clumps cannot shrink): no packing reaches it.
  if (compact_volume_ > 0.0 && start_stage_ == Compact && compact_volume_ <= solids_area_) {
    char why[240];
    std::snprintf(why, sizeof why, "%.6g m^2 is not more than the grains' own area, %.6g m^2 (a solid fraction of %.4g): "
                  "no packing reaches it", compact_volume_, solids_area_, solids_area_ / compact_volume_);
    throw InputError(scene.scene_file, "biaxial_protocol.compact_volume", why);
  }
}

double BiaxialProtocol::solid_fraction(const Scene& scene, double area) const {
  if (circular_) return measured_solid_fraction(scene, specimen_);
  double total = 0.0;
  for (double a : scene.grains.area) total += a;
  return area > 0.0 ? total / area : 0.0;
}

double BiaxialProtocol::compaction_stress(const Scene& scene, double area) const {
  if (circular_ || periodic_) return controlled_stress(scene, area).mean();
  return love_stress(scene, area, kinetic_).mean();
}

double BiaxialProtocol::volume_approach_rate(double area, double p, double dt) const {
  // The brake: near the jamming of an angular series the mean stress rises steeply; a fixed rate
  // would drive the grains into each other (overlaps of a radius) instead of letting them
  // rearrange, so the rate falls with the stress, to a tenth at compact_p_max, where a packing that
  // still has not reached the volume fails the stage.
  // h' = (I + L dt) h with L = -rate I: the area becomes area (1 - rate dt)^2, so this rate lands on
  // the target in one step (negative: the cell expands to it, where the stress can only fall and
  // nothing is braked).
  const double landing = (1.0 - std::sqrt(compact_volume_ / area)) / dt;
  if (landing <= 0.0) return std::max(landing, -compact_rate_);
  const double brake = std::max(0.1, 1.0 - std::max(0.0, p) / compact_p_max_);
  return std::min(landing, compact_rate_ * brake);
}

void BiaxialProtocol::compact_to_volume(Scene& scene, double p, double area) {
  note_progress("volume (m^2)", area, compact_volume_, kFirst);
  char why[400];
  // Landed (the cut last step leaves round-off only, ~1e-16 relative).
  if (std::fabs(area / compact_volume_ - 1.0) <= kVolumeLandingTolerance) {
    finish_stage(scene, p, area, "volume reached compact_volume", "");
  } else if (area > compact_volume_ && p >= compact_p_max_) {  // compressing: an expansion only unloads
    std::snprintf(why, sizeof why, "stage compact could not reach compact_volume = %.9g m^2: the mean Love stress reached "
                  "compact_p_max = %.4g Pa at volume %.9g m^2 (solid fraction %.4f against %.4f at the target): the "
                  "series jams looser than the target", compact_volume_, compact_p_max_, area, solids_area_ / area,
                  solids_area_ / compact_volume_);
    finish_stage(scene, p, area, "mean stress reached compact_p_max before compact_volume", why);
  } else if (stage_steps_ >= compact_steps_) {
    std::snprintf(why, sizeof why, "stage compact hit its step cap (compact_steps = %lld) at volume %.9g m^2 before "
                  "reaching compact_volume = %.9g m^2", compact_steps_, area, compact_volume_);
    finish_stage(scene, p, area, "compact_steps done", why);
  }
}

}  // namespace clump2d
