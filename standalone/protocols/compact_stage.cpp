// Stage compact and its equal-volume variant (compact_volume), which brings every series of one
// assembly to the same cell or box area, as the seed paper's fixed compaction strain does (section
// 4: "a strain rate equal to 0.005 in 500,000 cycles").
#include "protocols/compact_stage.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/input_error.hpp"

namespace clump2d {

namespace {
double optional_or(const ParamValues& p, const char* key, double fallback) {
  return p.given(key) ? p.number(key) : fallback;
}
bool any_touching(const Scene& scene) {  // O(pairs): asked only when the stage ends
  return std::any_of(scene.pairs.begin(), scene.pairs.end(), [](const ElementPair& p) { return p.touching != 0; });
}
}  // namespace

CompactStage::CompactStage(const ParamValues& p)
    : p_max_given_(p.given("compact_p_max")),
      rate_(p.number("compact_rate")),
      p_(optional_or(p, "compact_p", -1.0)),
      sf_(optional_or(p, "compact_solid_fraction", -1.0)),
      volume_(optional_or(p, "compact_volume", -1.0)),
      p_max_(optional_or(p, "compact_p_max", p.number("sigma0"))),
      steps_(p.integer("compact_steps")) {
  mu = optional_or(p, "compact_mu", -1.0);
}

void CompactStage::setup(const Scene& scene, const BiaxialSequence& seq, int start_stage) {
  if (volume_ >= 0.0) {
    const char* clash = p_ >= 0.0 ? "compact_p" : (sf_ >= 0.0 ? "compact_solid_fraction" : nullptr);
    if (clash)
      throw InputError(scene.scene_file, "biaxial_protocol.compact_volume",
                       std::string("stage 1 has one criterion: compact_volume and ") + clash + " are both set");
    if (!seq.boundary->has_volume())
      throw InputError(scene.scene_file, "biaxial_protocol.compact_volume",
                       "the circular specimen has no cell or box to bring to a volume (its measured solid fraction is "
                       "an interior one); use compact_p, or boundary = \"periodic\" or \"walls\"");
    if (!(volume_ > 0.0))
      throw InputError(scene.scene_file, "biaxial_protocol.compact_volume", "must be positive (m^2 per unit thickness)");
    if (p_max_given_ && !(p_max_ > 0.0))
      throw InputError(scene.scene_file, "biaxial_protocol.compact_p_max",
                       "must be positive (Pa): at 0 every packing, even a gas at zero stress, would count as jammed");
  } else if (p_max_given_) {
    throw InputError(scene.scene_file, "biaxial_protocol.compact_p_max",
                     "applies to the equal-volume stage 1 only: set compact_volume, or drop compact_p_max");
  }
  solids_area_ = 0.0;
  for (double a : scene.grains.area) solids_area_ += a;
  // The grains alone fill the target (rigid clumps cannot shrink): no packing reaches it.
  if (volume_ > 0.0 && start_stage == kCompact && volume_ <= solids_area_) {
    char why[240];
    std::snprintf(why, sizeof why, "%.6g m^2 is not more than the grains' own area, %.6g m^2 (a solid fraction of %.4g): "
                  "no packing reaches it", volume_, solids_area_, solids_area_ / volume_);
    throw InputError(scene.scene_file, "biaxial_protocol.compact_volume", why);
  }
}

void CompactStage::check(BiaxialSequence& seq, Scene& scene, const StepReading& r) {
  // The criterion is the mean Love stress of the grains (the help's), in a wall box too: the
  // walls' force per length can reach compact_p from a few grains hitting a wall.
  const double area = r.area;
  const double p_love = seq.stage_steps > 0 ? seq.boundary->compaction_stress(scene, area, seq.rates) : 0.0;
  p_now_ = p_love;
  if (volume_ > 0.0) return check_volume(seq, scene, p_love, area);
  // The solid fraction when it is the criterion (read once for the display and the test).
  const double sf = p_ < 0.0 && sf_ >= 0.0 ? seq.boundary->solid_fraction(scene, area) : -1.0;
  if (p_ >= 0.0) seq.note_progress("mean stress (Pa)", p_love, p_, 0.0);
  else if (sf >= 0.0) seq.note_progress("solid fraction", sf, sf_, kFromFirstReading);
  else seq.note_progress("step", static_cast<double>(seq.stage_steps), static_cast<double>(steps_), 0.0);
  char why[320];
  if (p_ >= 0.0 && p_love >= p_) {
    std::snprintf(why, sizeof why, "stage compact ended with no grain-grain contact (mean Love stress %.4g Pa from "
                  "wall contacts alone): a degenerate packing", p_love);
    seq.finish(scene, p_love, area, "mean stress reached compact_p", any_touching(scene) ? "" : why);
  } else if (sf_ >= 0.0 && (sf >= 0.0 ? sf : seq.boundary->solid_fraction(scene, area)) >= sf_) {
    seq.finish(scene, p_love, area, "solid fraction reached", "");
  } else if (seq.stage_steps >= steps_) {
    // With no stress or density criterion the step count is the criterion (the paper's "500,000
    // cycles"); with one, the cap means the criterion was not reached.
    std::snprintf(why, sizeof why, "stage compact hit its step cap (compact_steps = %lld) at mean Love stress %.4g Pa "
                  "before reaching its criterion", steps_, p_love);
    seq.finish(scene, p_love, area, "compact_steps done", p_ >= 0.0 || sf_ >= 0.0 ? why : "");
  }
}

Vec2 CompactStage::rates(BiaxialSequence& /*seq*/, Scene& scene, const StepReading& r) {
  const double rate = volume_ > 0.0 ? volume_approach_rate(r.area, p_now_, scene.dt) : rate_;
  return {rate, rate};
}

double CompactStage::volume_approach_rate(double area, double p, double dt) const {
  // The brake: near the jamming of an angular series the mean stress rises steeply; a fixed rate
  // would drive the grains into each other (overlaps of a radius) instead of letting them
  // rearrange, so the rate falls with the stress, to a tenth at compact_p_max, where a packing that
  // still has not reached the volume fails the stage.
  // h' = (I + L dt) h with L = -rate I: the area becomes area (1 - rate dt)^2, so this rate lands on
  // the target in one step (negative: the cell expands to it, where the stress can only fall and
  // nothing is braked).
  const double landing = (1.0 - std::sqrt(volume_ / area)) / dt;
  if (landing <= 0.0) return std::max(landing, -rate_);
  const double brake = std::max(0.1, 1.0 - std::max(0.0, p) / p_max_);
  return std::min(landing, rate_ * brake);
}

void CompactStage::check_volume(BiaxialSequence& seq, Scene& scene, double p, double area) {
  seq.note_progress("volume (m^2)", area, volume_, kFromFirstReading);
  char why[400];
  // Landed (the cut last step leaves round-off only, ~1e-16 relative).
  if (std::fabs(area / volume_ - 1.0) <= kVolumeLandingTolerance) {
    seq.finish(scene, p, area, "volume reached compact_volume", "");
  } else if (area > volume_ && p >= p_max_) {  // compressing: an expansion only unloads
    std::snprintf(why, sizeof why, "stage compact could not reach compact_volume = %.9g m^2: the mean Love stress reached "
                  "compact_p_max = %.4g Pa at volume %.9g m^2 (solid fraction %.4f against %.4f at the target): the "
                  "series jams looser than the target", volume_, p_max_, area, solids_area_ / area,
                  solids_area_ / volume_);
    seq.finish(scene, p, area, "mean stress reached compact_p_max before compact_volume", why);
  } else if (seq.stage_steps >= steps_) {
    std::snprintf(why, sizeof why, "stage compact hit its step cap (compact_steps = %lld) at volume %.9g m^2 before "
                  "reaching compact_volume = %.9g m^2", steps_, area, volume_);
    seq.finish(scene, p, area, "compact_steps done", why);
  }
}

}  // namespace clump2d
