#include "protocols/simple_shear_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/input_error.hpp"
#include "core/scene.hpp"
#include "core/state_io.hpp"
#include "protocols/biaxial_measure.hpp"
#include "protocols/biaxial_protocol.hpp"

namespace clump2d {

SimpleShearProtocol::SimpleShearProtocol(ParamValues p)
    : Engine(std::move(p)),
      sigma_n_(params_.number("sigma_n")),
      gamma_dot_(params_.number("shear_rate")),
      gamma_end_(params_.number("shear_strain")),
      tolerance_(params_.number("normal_stress_tolerance")),
      record_interval_(params_.integer("record_interval")),
      flip_(params_.boolean("flip")) {
  ServoSettings s;
  s.max_rate = params_.number("servo_max_rate");
  servo_ = StressServo(s);
}

std::vector<ParamSpec> SimpleShearProtocol::param_specs() {
  return {
      positive("sigma_n", "Pa", std::nullopt, "normal stress sigma_yy held by the servo (compression positive)"),
      positive("shear_rate", "1/s", std::nullopt, "shear strain rate gamma_dot = dv_x/dy of the cell"),
      positive("shear_strain", "-", std::nullopt, "shear strain gamma at which the run stops (any size: the cell flips)"),
      positive("servo_max_rate", "1/s", 1.0, "largest normal strain rate the servo may impose"),
      integer("record_interval", 1000, 1, 1e12, "steps between rows of the protocol's own curve (summary.json)"),
      boolean("flip", true, "replace h2 by h2 - h1 when the cell leans by more than half its width (long strains); "
                            "false: a shear_strain leaning the cell past the collider's narrowest cell is refused at setup"),
      number("normal_stress_tolerance", "-", kLateralStressTolerance, 0.0, 10.0,
             "largest mean |sigma_yy/sigma_n - 1| over the run's steps of a valid result (the biaxial lateral "
             "stress's criterion); above it the run is invalid (exit 4): sigma_n was not held"),
  };
}

void SimpleShearProtocol::setup(Scene& scene) {
  if (!scene.cell.periodic)
    throw InputError(scene.scene_file, "simple_shear_protocol", "simple shear skews a periodic cell: the scene needs [cell]");
  if (!scene.walls.empty())
    throw InputError(scene.scene_file, "simple_shear_protocol", "simple shear drives the periodic cell: the scene must have no [[wall]]");
  scene.axis_sums_requested = true;  // the servo's stiffness estimate (servo_stiffness)
  if (area_0_ <= 0.0) area_0_ = std::fabs(scene.cell.h.det());
  check_lean_limit(scene);
}

namespace {
// The cell's width across its second pair of edges (m): |det h| / |h2|, what the collider bins.
double width_across_h2(const Mat2& h) { return std::fabs(h.det()) / std::hypot(h.xy, h.yy); }
}  // namespace

double SimpleShearProtocol::lean_limit_gamma(const Scene& scene) const {
  // Without flips h2_x grows by h_yy per unit gamma (h_dot = L h; the normal strain, a few per
  // cent, neglected): the collider needs |det h| / |h2| >= 3 pair_range.
  const Mat2& h = scene.cell.h;
  const double widest = std::fabs(h.det()) / (kLeanLimitWidths * scene.pair_range);  // largest |h2|, m
  if (!(scene.pair_range > 0.0) || !(std::fabs(h.yy) > 0.0)) return std::numeric_limits<double>::infinity();
  if (widest <= std::fabs(h.yy)) return gamma_;
  return gamma_ + (std::sqrt(widest * widest - h.yy * h.yy) - h.xy) / std::fabs(h.yy);
}

void SimpleShearProtocol::check_lean_limit(const Scene& scene) const {
  if (flip_) return;
  const double limit = lean_limit_gamma(scene);
  if (gamma_end_ <= limit) return;
  char b[400];
  std::snprintf(b, sizeof b,
                "shear_strain = %g cannot be reached with flip = false: the cell leans as it shears, and at gamma = %.3g "
                "its width across the sheared edges falls below %g x the collider's pair range (%.4g m), the narrowest "
                "cell the collider can bin; set flip = true (the same lattice of images, any strain) or shear_strain "
                "<= %.3g",
                gamma_end_, limit, kLeanLimitWidths, scene.pair_range, limit);
  throw InputError(scene.scene_file, "engine.simple_shear_protocol.shear_strain", b);
}

bool SimpleShearProtocol::current_stage(Stage& out) const {
  // One stage, named for what it does (the biaxial test's stage "shear" is another test).
  out = {"simple_shear", 0};
  return true;
}

bool SimpleShearProtocol::flip_cell(Scene& scene) {
  Mat2& h = scene.cell.h;
  bool flipped = false;
  while (flip_ && std::fabs(h.xy) > 0.5 * std::fabs(h.xx)) {
    const double k = h.xy > 0.0 ? 1.0 : -1.0;  // h2 -= k h1 (h1 = (h.xx, h.yx))
    h.xy -= k * h.xx;
    h.yy -= k * h.yx;
    flipped = true;
  }
  if (flipped) {
    ++flips_;
    scene.pairs_valid = false;  // the images of every pair change: the collider lists them again
  }
  return flipped;
}

void SimpleShearProtocol::step(Scene& scene) {
  const double area = std::fabs(scene.cell.h.det());
  const Stress2 s = love_stress(scene, area, true);
  last_sigma_yy_ = s.yy;
  // Compression positive: the Love sigma_xy of a cell sheared at gamma_dot > 0 is negative; the
  // mobilised ratio is -sigma_xy / sigma_yy.
  last_ratio_ = s.yy != 0.0 ? -s.xy / s.yy : 0.0;
  // The servo's error on the stress it holds, from the state each step's forces leave (the first
  // step's stress is the starting state's, not the servo's doing).
  if (steps_ > 0) {
    const double err = std::fabs(s.yy / sigma_n_ - 1.0);
    err_max_ = std::max(err_max_, err);
    err_sum_ += err;
    ++err_n_;
  }
  if (steps_ % record_interval_ == 0) {
    curve_gamma_.push_back(gamma_);
    curve_ratio_.push_back(last_ratio_);
    curve_eps_v_.push_back((area - area_0_) / area_0_);
  }
  if (gamma_ >= gamma_end_ && !scene.stop_requested) {
    scene.stop_requested = true;
    scene.stop_reason = "simple_shear_protocol: gamma reached shear_strain";
  }
  // Without flips the dilation can lean the cell to the collider's limit before the strain read
  // at setup predicted: the run stops there, a marked result, rather than fail in the collider.
  if (!flip_ && !scene.stop_requested && scene.pair_range > 0.0 &&
      width_across_h2(scene.cell.h) < kLeanStopMargin * kLeanLimitWidths * scene.pair_range) {
    scene.stop_requested = true;
    scene.stop_reason = "simple_shear_protocol: the cell reached the collider's lean limit (flip = false)";
    lean_stopped_ = true;
  }
  const Vec2 k = servo_stiffness(scene, WallBox{}, true);
  const double rate_n = scene.stop_requested ? 0.0 : servo_.rate(sigma_n_, s.yy, k.y, scene.dt);
  const double gd = scene.stop_requested ? 0.0 : gamma_dot_;
  // The integrator moves the grains and the cell with this L in this step (x_dot = L x + v).
  scene.cell.velocity_gradient = {0.0, gd, 0.0, -rate_n};
  gamma_ += gd * scene.dt;
  ++steps_;
  // After this step's forces (on the old images), before the integrator: it moves the cell with
  // the equivalent basis, and the next step's collider lists the pairs on it.
  flip_cell(scene);
}

void SimpleShearProtocol::save_state(StateWriter& w) const {
  w.f64(gamma_);
  w.f64(area_0_);
  w.i64(flips_);
  w.i64(steps_);
  servo_.save(w);
  w.f64s(curve_gamma_);
  w.f64s(curve_ratio_);
  w.f64s(curve_eps_v_);
  w.f64(err_max_);
  w.f64(err_sum_);
  w.i64(err_n_);
}

void SimpleShearProtocol::load_state(StateReader& r) {
  gamma_ = r.finite_f64("simple_shear_protocol.gamma");
  area_0_ = r.finite_f64("simple_shear_protocol.area_0");
  flips_ = static_cast<int>(r.i64_in(0, std::numeric_limits<int>::max(), "simple_shear_protocol.flips"));
  steps_ = r.i64_in(0, std::numeric_limits<std::int64_t>::max(), "simple_shear_protocol.steps");
  servo_.load(r, "simple_shear_protocol.servo");
  curve_gamma_ = r.f64s();
  curve_ratio_ = r.f64s();
  curve_eps_v_ = r.f64s();
  // They decide validity: a NaN sum would pass the tolerance test.
  err_max_ = r.finite_f64("simple_shear_protocol.normal_stress_error_max");
  err_sum_ = r.finite_f64("simple_shear_protocol.normal_stress_error_sum");
  err_n_ = r.i64_in(0, std::numeric_limits<std::int64_t>::max(), "simple_shear_protocol.normal_stress_error_count");
}

double SimpleShearProtocol::normal_stress_error_mean() const {
  return err_n_ > 0 ? err_sum_ / static_cast<double>(err_n_) : 0.0;
}

std::vector<std::string> SimpleShearProtocol::invalid_reasons() const {
  std::vector<std::string> out;
  if (gamma_ < gamma_end_)
    out.push_back("simple_shear_protocol: the run ended at gamma = " + std::to_string(gamma_) + " before shear_strain = " +
                  std::to_string(gamma_end_) +
                  (lean_stopped_ ? ", where the cell without flips (flip = false) became too narrow for the collider to bin "
                                   "(set flip = true)"
                                 : ""));
  const double mean = normal_stress_error_mean();
  if (err_n_ > 0 && !(mean <= tolerance_)) {
    char buf[360];
    std::snprintf(buf, sizeof buf,
                  "simple_shear_protocol did not hold the normal stress: mean |sigma_yy/sigma_n - 1| = %.1f %% (max %.0f %%, "
                  "sigma_yy at the end %.4g Pa against sigma_n = %.4g Pa) above normal_stress_tolerance = %.1f %%: "
                  "not a constant-sigma_n test (raise servo_max_rate, or lower shear_rate)",
                  100.0 * mean, 100.0 * err_max_, last_sigma_yy_, sigma_n_, 100.0 * tolerance_);
    out.push_back(buf);
  }
  return out;
}

std::string SimpleShearProtocol::summary_json() const {
  nlohmann::ordered_json j, c;
  c["sigma_n_Pa"] = sigma_n_;
  c["shear_rate_per_s"] = gamma_dot_;
  c["gamma_final"] = gamma_;
  c["flips"] = flips_;
  const auto peak = std::max_element(curve_ratio_.begin(), curve_ratio_.end());
  if (peak != curve_ratio_.end()) {
    c["tau_over_sigma_n_peak"] = *peak;
    c["gamma_at_peak"] = curve_gamma_[static_cast<std::size_t>(peak - curve_ratio_.begin())];
    c["eps_v_final"] = curve_eps_v_.back();
  }
  c["sigma_yy_final_Pa"] = last_sigma_yy_;
  c["normal_stress_mean_rel_error"] = normal_stress_error_mean();
  c["normal_stress_max_rel_error"] = err_max_;
  c["normal_stress_tolerance"] = tolerance_;
  c["gamma"] = curve_gamma_;
  c["tau_over_sigma_n"] = curve_ratio_;
  c["eps_v"] = curve_eps_v_;
  j["simple_shear"] = c;
  return j.dump();
}

}  // namespace clump2d
