#include "protocols/biaxial_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "core/input_error.hpp"
#include "core/observables.hpp"
#include "core/scene.hpp"
#include "core/state_io.hpp"

namespace clump2d {

namespace {
// note_progress: the fraction counts from the stage's first reading.
constexpr double kFirst = std::numeric_limits<double>::quiet_NaN();
static_assert(kMinLoadBearingCoordination == 1.0, "stage 2's end reason names it: 'coordination below 1'");
}  // namespace

Stress2 BiaxialProtocol::controlled_stress(const Scene& scene, double area) const {
  if (circular_) return interior_love_stress(scene, specimen_, kinetic_, Mat2{-rate_x_, 0.0, 0.0, -rate_y_});
  if (!periodic_ && wall_control_) return wall_stress(scene, box_);
  return love_stress(scene, area, kinetic_);
}

Vec2 BiaxialProtocol::domain(const Scene& scene) const {
  if (!circular_) return biaxial_domain(scene, box_);
  // The driven boundary's extent: the setup diameter stretched by F (diagonal: L has no shear).
  return {2.0 * specimen_.setup_radius * specimen_.F.xx, 2.0 * specimen_.setup_radius * specimen_.F.yy};
}

bool BiaxialProtocol::refine_observation(const Scene& scene, Observation& o) const {
  if (!circular_) return false;
  const Vec2 size = domain(scene);
  o.width = size.x;
  o.height = size.y;
  o.area = specimen_.measure_area();
  const Stress2 s = interior_love_stress(scene, specimen_, false, Mat2::zero());
  o.sxx = s.xx;
  o.syy = s.yy;
  o.sxy = s.xy;
  // The wall columns hold the boundary-layer estimate (tractions of the driven layer).
  const Stress2 b = boundary_layer_stress(scene, specimen_);
  o.sxx_wall = b.xx;
  o.syy_wall = b.yy;
  o.solid_fraction = measured_solid_fraction(scene, specimen_);
  return true;
}

void BiaxialProtocol::setup(Scene& scene) {
  if (end_stage_ < start_stage_)
    throw InputError(scene.scene_file, "biaxial_protocol.end_stage",
                     std::string("end_stage = \"") + kStageNames[end_stage_] + "\" comes before start_stage = \"" +
                         kStageNames[start_stage_] + "\": no stage would run");
  setup_compaction(scene);
  // The servo's stiffness estimate in a periodic cell reads the laws' axis sums (servo_stiffness).
  scene.axis_sums_requested = true;
  if (circular_) {
    if (scene.cell.periodic)
      throw InputError(scene.scene_file, "biaxial_protocol.boundary",
                       "boundary = \"circular\" is an open specimen and cannot run in a periodic cell (drop [cell] or set "
                       "[cell] periodic = false; generate with [assembly] region = \"circle\")");
    if (!scene.walls.empty())
      throw InputError(scene.scene_file, "biaxial_protocol.boundary",
                       "boundary = \"circular\" drives its outer layer of grains: the scene must have no [[wall]]");
    bounding_radius_.assign(scene.grains.size(), 0.0);
    for (std::size_t g = 0; g < scene.grains.size(); ++g) {
      const int e0 = scene.grains.first_element[g], e1 = e0 + scene.grains.element_count[g];
      for (int e = e0; e < e1; ++e)
        bounding_radius_[g] = std::max(bounding_radius_[g], std::hypot(scene.elements.wx[e] - scene.grains.x[g],
                                                                       scene.elements.wy[e] - scene.grains.y[g]) +
                                                                scene.elements.radius[e]);
    }
    if (stage_ < 0) {
      init_specimen(scene, specimen_);
      // Starting after compaction (e.g. --from a prep state): the layer exists from the start.
      if (start_stage_ != Compact) select_layer(scene, specimen_, false);
      strain_reference_ = domain(scene);
      std::fprintf(stderr, "biaxial_protocol: circular specimen R = %.4g m, d_max = %.4g m, centre (%.4g, %.4g) m%s\n",
                   specimen_.radius, specimen_.d_max, specimen_.centre.x, specimen_.centre.y,
                   start_stage_ != Compact ? "" : " (outer layer selected when compaction ends)");
      if (specimen_.measure_radius() <= 0.0)
        throw InputError(scene.scene_file, "biaxial_protocol.circular_margin",
                         "the measurement circle is empty: R - (circular_layer + circular_margin) d_max <= 0 (R = " +
                             std::to_string(specimen_.radius) + " m, d_max = " + std::to_string(specimen_.d_max) +
                             " m); use more grains or a thinner layer / margin");
    }
  }
  if (periodic_ && !scene.cell.periodic)
    throw InputError(scene.scene_file, "cell",
                     "biaxial_protocol boundary = \"periodic\" needs a periodic cell: add [cell] periodic = true (the "
                     "cell is then the assembly's), or choose boundary = \"walls\" or \"circular\"");
  if (!periodic_ && !circular_ && scene.cell.periodic)
    throw InputError(scene.scene_file, "biaxial_protocol.boundary",
                     "boundary = \"walls\" cannot run in a periodic cell (set [cell] periodic = false or drop it)");
  box_ = find_wall_box(scene);
  if (!periodic_ && !circular_ && !box_.complete()) {
    if (box_.left >= 0 || box_.right >= 0 || box_.bottom >= 0 || box_.top >= 0)
      throw InputError(scene.scene_file, "wall",
                       "biaxial_protocol boundary = \"walls\": walls named left, right, bottom and top are all needed (or "
                       "none, to have them placed around the grains)");
    // No box in the scene: close the grains' bounding box with four frictionless walls.
    const auto& el = scene.elements;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (std::size_t e = 0; e < el.size(); ++e) {
      x0 = std::min(x0, el.wx[e] - el.radius[e]);
      x1 = std::max(x1, el.wx[e] + el.radius[e]);
      y0 = std::min(y0, el.wy[e] - el.radius[e]);
      y1 = std::max(y1, el.wy[e] + el.radius[e]);
    }
    auto add = [&](const char* name, Vec2 point, Vec2 normal) {
      Wall w;
      w.name = name;
      w.point = point;
      w.normal = normal;
      scene.walls.push_back(w);
    };
    add("left", {x0, 0.0}, {1.0, 0.0});
    add("right", {x1, 0.0}, {-1.0, 0.0});
    add("bottom", {0.0, y0}, {0.0, 1.0});
    add("top", {0.0, y1}, {0.0, -1.0});
    box_ = find_wall_box(scene);
    scene.pairs_valid = false;
  }
  if (!periodic_ && !circular_) {
    auto expect = [&](int i, Vec2 n, const char* name) {
      const Vec2 m = scene.walls[static_cast<std::size_t>(i)].normal;
      if (std::fabs(m.x - n.x) > 1e-9 || std::fabs(m.y - n.y) > 1e-9)
        throw InputError(scene.scene_file, std::string("wall.") + name + ".normal",
                         std::string("biaxial_protocol: wall '") + name + "' must have normal (" + std::to_string(n.x) +
                             ", " + std::to_string(n.y) + ")");
    };
    expect(box_.left, {1, 0}, "left");
    expect(box_.right, {-1, 0}, "right");
    expect(box_.bottom, {0, 1}, "bottom");
    expect(box_.top, {0, -1}, "top");
  }

  // Inertial number of the shear stage, I = rate d sqrt(rho / sigma0), with d the mean
  // area-equivalent grain diameter and rho the grain density (MiDi 2004; quasi-static below 1e-3).
  const auto& g = scene.grains;
  double dsum = 0.0, mass = 0.0, area = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    dsum += std::sqrt(4.0 * g.area[i] / M_PI);
    mass += g.mass[i];
    area += g.area[i];
  }
  mean_diameter_ = g.size() ? dsum / static_cast<double>(g.size()) : 0.0;
  bulk_density_ = area > 0.0 ? mass / area : 0.0;
  inertial_number_ = shear_rate_ * mean_diameter_ * std::sqrt(bulk_density_ / sigma0_);
  std::fprintf(stderr, "biaxial_protocol: inertial number of the shear stage I = %.3g (rate %.3g 1/s, d %.3g m, rho %.4g kg/m^3, sigma0 %.3g Pa)\n",
               inertial_number_, shear_rate_, mean_diameter_, bulk_density_, sigma0_);
  if (inertial_number_ > 1e-3)
    std::fprintf(stderr, "biaxial_protocol: WARNING: I = %.3g > 1e-3, the shear is not quasi-static; lower shear_rate\n",
                 inertial_number_);

  if (stage_ < 0) enter(scene, start_stage_, "");
  // In force from the first step (or the first step after a resume): the laws run before this
  // engine sets it again.
  clump2d::override_friction(scene, mu_[pending_stage_ >= 0 ? pending_stage_ : stage_]);
}

bool BiaxialProtocol::current_stage(Engine::Stage& out) const {
  if (stage_ < 0) return false;
  out = {kStageNames[stage_], stage_};
  return true;
}

bool BiaxialProtocol::strain_reference(Vec2& size) const {
  if (!(strain_reference_.x > 0.0)) return false;
  size = strain_reference_;
  return true;
}

void BiaxialProtocol::enter(Scene& scene, int stage, const std::string& reason_of_previous) {
  if (stage_ >= 0 && records_[stage_].end_step < 0) {
    StageRecord& r = records_[stage_];
    r.end_step = scene.step;
    r.end_reason = reason_of_previous;
  }
  stage_ = stage;
  stage_steps_ = 0;
  hold_ = 0;
  records_[stage].start_step = scene.step;
  if (circular_ && stage > Compact && !specimen_.selected) {
    const int n = select_layer(scene, specimen_, true);
    std::fprintf(stderr, "biaxial_protocol: circular: %d of %zu grains in the driven layer (R = %.4g m, d_max = %.4g m), "
                 "measurement radius %.4g m\n", n, scene.grains.size(), specimen_.radius, specimen_.d_max,
                 specimen_.measure_radius());
  }
  if (stage == Consolidate) {
    circ_servo_.reset();
    servo_x_.reset();
    servo_y_.reset();
    servo_x_.set_max_rate(cons_max_rate_);
    servo_y_.set_max_rate(cons_max_rate_);
  }
  if (stage == Shear) {
    // Strains of the test count from here: eps_a and eps_v in series.csv and the summary.
    const Vec2 size = domain(scene);
    strain_reference_ = size;
    shear_start_solid_fraction_ = solid_fraction(scene, size.x * size.y);
    servo_y_.reset();
    servo_x_.set_max_rate(shear_max_rate_);
    err_max_ = err_max_settled_ = err_sum_ = err_sq_ = 0.0;
    err_n_ = 0;
  }
}

void BiaxialProtocol::apply_rates(Scene& scene) {
  if (circular_) {
    const Mat2 L{-rate_x_, 0.0, 0.0, -rate_y_};
    const Mat2 inc = scene.dt * L;
    if (specimen_.selected) {
      drive_layer(scene, specimen_, L);
    } else {
      // Compaction before the layer exists: a frictionless circle of radius F R_setup moving with
      // the field, as a velocity constraint. A grain whose bounding circle reaches it and whose
      // radial velocity after this step's kick would exceed the circle's gets that radial velocity
      // (its tangential velocity is kept); the kick is compensated so that after the integrator it
      // moves exactly with the circle. The constraint's work is the kinetic energy it changes,
      // booked as boundary work.
      auto& g = scene.grains;
      const Vec2 c = specimen_.centre;
      const double rb_limit = specimen_.F.xx * specimen_.setup_radius;
      double work = 0.0;
      for (std::size_t i = 0; i < g.size(); ++i) {
        const Vec2 d{g.x[i] - c.x, g.y[i] - c.y};
        const double r = norm(d);
        if (!(r > 0.0) || r + bounding_radius_[i] < rb_limit) continue;
        const Vec2 n = (1.0 / r) * d;
        const double target = dot(L * d, n);                              // m/s, the circle's radial velocity here
        const double kick = dot(Vec2{g.fx[i], g.fy[i]}, n) * g.inv_mass[i] * scene.dt;  // this step's radial kick
        const double vr = g.vx[i] * n.x + g.vy[i] * n.y;
        if (vr + kick <= target) continue;
        const double dv = (target - kick) - vr;
        const double vx0 = g.vx[i], vy0 = g.vy[i];
        g.vx[i] += dv * n.x;
        g.vy[i] += dv * n.y;
        work += 0.5 * g.mass[i] * (g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] - vx0 * vx0 - vy0 * vy0);
      }
      scene.energy.boundary_work += work;
    }
    // The boundary moves as the integrator will move it this step: x - c <- (I + L dt)(x - c).
    specimen_.F = (Mat2::identity() + inc) * specimen_.F;
    return;
  }
  if (periodic_) {
    // Compression positive rates shrink the cell: L = diag(-rate_x, -rate_y), no rotation/shear.
    scene.cell.velocity_gradient = {-rate_x_, 0.0, 0.0, -rate_y_};
    return;
  }
  const Vec2 size = biaxial_domain(scene, box_);
  auto& w = scene.walls;
  w[static_cast<std::size_t>(box_.left)].velocity = {0.5 * rate_x_ * size.x, 0.0};
  w[static_cast<std::size_t>(box_.right)].velocity = {-0.5 * rate_x_ * size.x, 0.0};
  w[static_cast<std::size_t>(box_.bottom)].velocity = {0.0, 0.5 * rate_y_ * size.y};
  w[static_cast<std::size_t>(box_.top)].velocity = {0.0, -0.5 * rate_y_ * size.y};
}

void BiaxialProtocol::finish_stage(Scene& scene, double p, double area, const std::string& reason,
                                   const std::string& failure) {
  StageRecord& r = records_[stage_];
  r.p_end = p;
  r.solid_fraction_end = solid_fraction(scene, area);
  r.unbalanced_end = unbalanced_ratio(scene);
  r.failure = failure;
  // This step is the stage's last: it ends with it (the snapshot after it is the stage's end).
  r.end_step = scene.step + 1;
  r.end_reason = reason;
  stage_end_tag_ = std::to_string(stage_) + "_" + kStageNames[stage_];
  if (!failure.empty()) {
    // The later stages would run on a state that is not what they assume: stop here, with every
    // output written and the run marked invalid (invalid_reasons), instead of shearing for hours.
    scene.stop_requested = true;
    scene.stop_reason = std::string("biaxial_protocol: stage ") + kStageNames[stage_] + " failed";
    return;
  }
  if (stage_ == end_stage_ && stage_ < Shear) {
    // The last stage asked for: the state after this step is the run's result (its snapshot).
    scene.stop_requested = true;
    scene.stop_reason = std::string("biaxial_protocol: end_stage ") + kStageNames[stage_] + " reached";
    return;
  }
  if (stage_ < Shear) {
    pending_stage_ = stage_ + 1;
    pending_reason_ = reason;
  }
}

void BiaxialProtocol::note_progress(const char* measure, double value, double target, double start, bool log) {
  if (progress_stage_ != stage_) {
    progress_stage_ = stage_;
    progress_first_ = std::isnan(start) ? value : start;
  }
  progress_measure_ = measure;
  progress_value_ = value;
  progress_target_ = target;
  progress_log_ = log;
}

Engine::StageProgress BiaxialProtocol::stage_progress() const {
  StageProgress p;
  p.staged = true;
  for (int k = stage_ - 1; k >= 0; --k)
    if (records_[k].end_step >= 0) {
      p.last_end = records_[k].end_reason;
      break;
    }
  if (progress_stage_ != stage_ || stage_ < 0) return p;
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

void BiaxialProtocol::step(Scene& scene) {
  stage_end_tag_.clear();
  if (pending_stage_ >= 0) {  // the previous step ended a stage: the next one starts now
    const int next = pending_stage_;
    pending_stage_ = -1;
    enter(scene, next, pending_reason_);
  }
  const Vec2 size = domain(scene);
  const double area = periodic_ ? std::fabs(scene.cell.h.det()) : size.x * size.y;
  const Stress2 s = controlled_stress(scene, area);
  const bool check = (stage_steps_ % check_interval_) == 0 && stage_steps_ > 0;
  if (check) last_unbalanced_ = unbalanced_ratio(scene);

  // Stage transitions, on this step's forces. A stage whose criterion is met ends after this step
  // (its rates below are still its own) and the next starts with the next step, so the state
  // between the two steps is the stage's end: its snapshot, and a run --from it, continue exactly.
  // O(pairs): asked only when a stage ends.
  auto touching = [&scene]() {
    return std::any_of(scene.pairs.begin(), scene.pairs.end(), [](const ElementPair& p) { return p.touching != 0; });
  };
  char why[320];
  double compact_p_now = 0.0;  // Pa, the compaction stage's mean stress read this step
  switch (stage_) {
    case Compact: {
      // The criterion is the mean Love stress of the grains (the help's), in a wall box too: the
      // walls' force per length can reach compact_p from a few grains hitting a wall.
      const double p_love = stage_steps_ > 0 ? compaction_stress(scene, area) : 0.0;
      compact_p_now = p_love;
      if (compact_volume_ > 0.0) {
        compact_to_volume(scene, p_love, area);
        break;
      }
      // The solid fraction when it is the criterion (read once for the display and the test).
      const double sf = compact_p_ < 0.0 && compact_sf_ >= 0.0 ? solid_fraction(scene, area) : -1.0;
      if (compact_p_ >= 0.0) note_progress("mean stress (Pa)", p_love, compact_p_, 0.0);
      else if (sf >= 0.0) note_progress("solid fraction", sf, compact_sf_, kFirst);
      else note_progress("step", static_cast<double>(stage_steps_), static_cast<double>(compact_steps_), 0.0);
      if (compact_p_ >= 0.0 && p_love >= compact_p_) {
        std::snprintf(why, sizeof why, "stage compact ended with no grain-grain contact (mean Love stress %.4g Pa from "
                      "wall contacts alone): a degenerate packing", p_love);
        finish_stage(scene, p_love, area, "mean stress reached compact_p", touching() ? "" : why);
      } else if (compact_sf_ >= 0.0 && (sf >= 0.0 ? sf : solid_fraction(scene, area)) >= compact_sf_) {
        finish_stage(scene, p_love, area, "solid fraction reached", "");
      } else if (stage_steps_ >= compact_steps_) {
        // With no stress or density criterion the step count is the criterion (the paper's
        // "500,000 cycles"); with one, the cap means the criterion was not reached.
        std::snprintf(why, sizeof why, "stage compact hit its step cap (compact_steps = %lld) at mean Love stress %.4g Pa "
                      "before reaching its criterion", compact_steps_, p_love);
        finish_stage(scene, p_love, area, "compact_steps done", compact_p_ >= 0.0 || compact_sf_ >= 0.0 ? why : "");
      }
      break;
    }
    case Equilibrate:
      if (eq_unbalanced_ > 0.0 && check) note_progress("unbalanced ratio", last_unbalanced_, eq_unbalanced_, kFirst, true);
      else if (!(eq_unbalanced_ > 0.0)) note_progress("step", static_cast<double>(stage_steps_), static_cast<double>(eq_steps_), 0.0);
      // A small ratio is an equilibrium only on a load-bearing network; without one (a gas, no contact)
      // the packing came apart at zero strain rate.
      if (check && eq_unbalanced_ > 0.0 && last_unbalanced_ <= eq_unbalanced_) {
        std::vector<long long> scratch;  // once per run: stage 2 ends here
        const double z = load_bearing_coordination(scene, scratch);
        const bool jammed = z >= kMinLoadBearingCoordination;
        if (!jammed)
          std::snprintf(why, sizeof why, "stage equilibrate ended unjammed (coordination %.3g < %g contact per grain, walls "
                        "included: a gas whose free grains carry no force, not an equilibrium); set "
                        "allow_unjammed_equilibrium = true if stage 3 is meant to close the packing again", z,
                        kMinLoadBearingCoordination);
        finish_stage(scene, s.mean(), area, jammed ? "unbalanced ratio below tolerance" : "unjammed at zero strain rate "
                     "(coordination below 1)", jammed || allow_unjammed_ ? "" : why);
      } else if (stage_steps_ >= eq_steps_) {
        // equilibrate_unbalanced = 0 asks for a relaxation of equilibrate_steps: the count is the
        // criterion then, and reaching it is no failure (nor a claim of equilibrium: no network test).
        std::snprintf(why, sizeof why, "stage equilibrate hit its step cap (equilibrate_steps = %lld) at unbalanced ratio "
                      "%.3g > %.3g", eq_steps_, last_unbalanced_, eq_unbalanced_);
        finish_stage(scene, s.mean(), area, "step cap (equilibrate_steps) reached", eq_unbalanced_ > 0.0 ? why : "");
      }
      break;
    case Consolidate:
      note_progress("mean stress (Pa)", s.mean(), sigma0_, kFirst);
      if (check) {
        const bool ok = std::fabs(s.xx / sigma0_ - 1.0) <= cons_tol_ && std::fabs(s.yy / sigma0_ - 1.0) <= cons_tol_ &&
                        last_unbalanced_ <= cons_unbalanced_;
        hold_ = ok ? hold_ + 1 : 0;
        if (hold_ >= cons_hold_) finish_stage(scene, s.mean(), area, "sigma0 reached within tolerance", "");
      }
      if (pending_stage_ < 0 && stage_steps_ >= cons_steps_) {
        std::snprintf(why, sizeof why, "stage consolidate hit its step cap (consolidate_steps = %lld) at sxx = %.4g Pa, "
                      "syy = %.4g Pa against sigma0 = %.4g Pa (tolerance %.3g), unbalanced ratio %.3g",
                      cons_steps_, s.xx, s.yy, sigma0_, cons_tol_, last_unbalanced_);
        finish_stage(scene, s.mean(), area, "step cap (consolidate_steps) reached", why);
      }
      break;
    case Shear: {
      const Vec2 ref = strain_reference_;
      const double eps_a = ref.y > 0.0 ? -std::log(size.y / ref.y) : 0.0;
      note_progress("eps_a", eps_a, shear_strain_, 0.0);
      if (eps_a >= shear_strain_ && !scene.stop_requested) {
        finish_stage(scene, s.mean(), area, "axial strain reached shear_strain", "");
        scene.stop_requested = true;
        scene.stop_reason = "biaxial_protocol: eps_a reached shear_strain";
      }
      // Servo error of the lateral stress (the quantity the servo holds), per step.
      if (stage_steps_ > 0) {
        const double err = std::fabs(s.xx / sigma0_ - 1.0);
        err_max_ = std::max(err_max_, err);
        if (eps_a >= 0.01) err_max_settled_ = std::max(err_max_settled_, err);
        err_sum_ += err;
        err_sq_ += err * err;
        ++err_n_;
      }
      break;
    }
  }
  // The laws of the next step run before this engine: they use the friction of the stage that
  // step belongs to.
  clump2d::override_friction(scene, mu_[pending_stage_ >= 0 ? pending_stage_ : stage_]);

  // Strain rates of this step for this stage (its last step if it ended).
  if (stage_ >= Consolidate && (stage_steps_ % stiffness_interval_ == 0 || !(stiffness_.x > 0.0))) {
    if (circular_) {
      // The inner loop's plant is the boundary tractions (circular_servo.hpp); the outer loop's
      // time constant follows the specimen's transit time.
      stiffness_ = boundary_layer_stiffness(scene, specimen_);
      circ_servo_.response_steps = specimen_response_steps(scene, specimen_, circ_servo_time_);
    } else {
      stiffness_ = servo_stiffness(scene, box_, periodic_);
    }
  }
  switch (stage_) {
    case Compact:
      rate_x_ = rate_y_ = compact_volume_ > 0.0 ? volume_approach_rate(area, compact_p_now, scene.dt) : compact_rate_;
      break;
    case Equilibrate:
      rate_x_ = rate_y_ = 0.0;
      break;
    case Consolidate:
      if (circular_) {
        const Stress2 b = boundary_layer_stress(scene, specimen_);
        const double n = circ_servo_.response_steps;
        rate_x_ = cascade_rate(servo_x_, circ_servo_.correction.x, sigma0_, s.xx, b.xx, stiffness_.x, scene.dt, n);
        rate_y_ = cascade_rate(servo_y_, circ_servo_.correction.y, sigma0_, s.yy, b.yy, stiffness_.y, scene.dt, n);
      } else {
        rate_x_ = servo_x_.rate(sigma0_, s.xx, stiffness_.x, scene.dt);
        rate_y_ = servo_y_.rate(sigma0_, s.yy, stiffness_.y, scene.dt);
      }
      break;
    case Shear:
      if (circular_) {
        const Stress2 b = boundary_layer_stress(scene, specimen_);
        // No consolidation in this run (start_stage = shear, --from a state that does not carry the
        // protocol's): the outer loop starts from the difference the margin ring makes now, not
        // from 0, which would first drive the boundary to sigma0 and unload an arched interior.
        if (stage_steps_ == 0 && records_[Consolidate].start_step < 0) circ_servo_.start_from(s, b, sigma0_);
        rate_x_ = cascade_rate(servo_x_, circ_servo_.correction.x, sigma0_, s.xx, b.xx, stiffness_.x, scene.dt,
                               circ_servo_.response_steps);
      } else {
        rate_x_ = servo_x_.rate(sigma0_, s.xx, stiffness_.x, scene.dt);
      }
      rate_y_ = shear_rate_;
      break;
  }
  if (scene.stop_requested) rate_x_ = rate_y_ = 0.0;
  apply_rates(scene);
  ++stage_steps_;
}


}  // namespace clump2d
