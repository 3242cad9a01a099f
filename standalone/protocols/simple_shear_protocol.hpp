// simple_shear_protocol: a periodic cell sheared by skewing, at constant normal stress. The cell's
// velocity gradient is
//   L = [[0, gamma_dot], [0, -rate_n]]     (v_x = gamma_dot y: the top image row moves along +x)
// with rate_n (1/s, compression positive) from a stress servo that holds the Love stress sigma_yy
// at sigma_n (the biaxial servo, stress_servo.hpp, on the affine stiffness of the y axis). The shear
// strain gamma = sum gamma_dot dt. Long strains need the cell flip: when the second edge vector
// h2 leans by more than half the first (h2_x > h1_x / 2) it is replaced by h2 - h1, the same
// lattice of images with a less skewed cell (Lees-Edwards' equivalent basis), and the collider
// rebuilds its list on it; nothing physical changes.
// Its own outputs: every `record_interval` steps a row of gamma, tau/sigma_n = -sigma_xy / sigma_yy
// (the mobilised stress ratio; compression positive, so positive for gamma_dot > 0) and eps_v = (A - A_0)/A_0 (dilation
// positive) is kept, and summary.json gets them as "simple_shear": {gamma, tau_over_sigma_n,
// eps_v} arrays, with the peak and the final values and the number of flips. The run stops at
// gamma = shear_strain. A simple shear is a constant-sigma_n test only while sigma_n is held: the
// criterion is the biaxial lateral stress's (biaxial_protocol.hpp), the mean over the run's steps of
// |sigma_yy/sigma_n - 1| against `normal_stress_tolerance` (default kLateralStressTolerance); above
// it the run is invalid (a servo too slow for the dilation lets sigma_yy run away). YADE: PeriTriaxController has no shear; Peri3dController(goal on xy);
// LIGGGHTS: fix deform xy erate with remap v, and its box flip.
#pragma once

#include <string>
#include <vector>

#include "core/engine.hpp"
#include "protocols/protocol.hpp"
#include "protocols/stress_servo.hpp"

namespace clump2d {

class SimpleShearProtocol final : public Engine, public Protocol {
 public:
  explicit SimpleShearProtocol(ParamValues p);
  static std::vector<ParamSpec> param_specs();
  const char* type() const override { return "simple_shear_protocol"; }
  void setup(Scene& scene) override;
  void step(Scene& scene) override;
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;
  std::string summary_json() const override;
  std::vector<std::string> invalid_reasons() const override;
  bool current_stage(Stage& out) const override;

  double gamma() const { return gamma_; }
  int flips() const { return flips_; }
  double normal_stress_error_mean() const;  // mean |sigma_yy/sigma_n - 1| so far, -

 private:
  // Replaces h2 by h2 - h1 while h2 leans by more than half of h1 (either way); true if it did.
  bool flip_cell(Scene& scene);
  // Without flips: the gamma at which the cell's width across h2 reaches kLeanLimitWidths x the
  // collider's pair range (infinite without a collider), and the setup's refusal of a shear_strain
  // beyond it (InputError, exit 2).
  double lean_limit_gamma(const Scene& scene) const;
  void check_lean_limit(const Scene& scene) const;
  static constexpr double kLeanLimitWidths = 3.0;  // the collider's narrowest cell, in pair ranges
  static constexpr double kLeanStopMargin = 1.01;  // the step's stop, ahead of the collider's refusal
  bool lean_stopped_ = false;  // the run stopped at the lean limit (not saved: it ends the run)

  double sigma_n_, gamma_dot_, gamma_end_, tolerance_;
  long long record_interval_;
  bool flip_;
  StressServo servo_;
  double gamma_ = 0.0, area_0_ = 0.0;
  int flips_ = 0;
  long long steps_ = 0;
  double last_ratio_ = 0.0, last_sigma_yy_ = 0.0;
  // |sigma_yy/sigma_n - 1| over the steps (-): the largest, the sum and the count of the mean.
  double err_max_ = 0.0, err_sum_ = 0.0;
  long long err_n_ = 0;
  std::vector<double> curve_gamma_, curve_ratio_, curve_eps_v_;
};

}  // namespace clump2d
