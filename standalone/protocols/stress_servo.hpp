// A stress servo: turns the error between a target and a measured stress into a strain rate of one
// axis of the periodic cell or of one pair of walls. Discrete PI controller on strain increments
// with the gain set from the current stiffness estimate (PFC's wall servo, Itasca; YADE's
// PeriTriaxController uses the same stiffness-scaled idea), a rate limit and conditional
// integration (no wind-up while the rate is clamped):
//
//   e_n     = sigma_target - sigma_n                        (Pa, compression positive)
//   S_n     = S_{n-1} + e_n                                 (only while not clamped)
//   d_eps_n = (gain * e_n + integral_gain * S_n) / E_n      (strain increment this step, -)
//   rate_n  = clamp(d_eps_n / dt, -max_rate, max_rate)      (1/s, compression positive)
//
// E_n (Pa) is dsigma/deps of the measured stress at fixed grain positions: the affine stiffness of
// the contact network for a periodic cell, the stiffness of the wall contacts for a wall box (see
// biaxial_stiffness.hpp). The real response is softer (grains rearrange), so gain < 1 removes a
// fraction `gain` of the error per step at most and cannot overshoot in one step. The integral
// term removes the steady error a pure P servo keeps while shearing (the lateral stress drifts at
// a rate proportional to the axial rate). On the affine plant sigma_{n+1} = sigma_n + E d_eps_n the
// loop e_{n+1} = e_n - gain e_n - integral_gain S_n has the characteristic polynomial
// z^2 - (2 - gain - ki) z + (1 - gain): critically damped at ki = (1 - sqrt(1 - gain))^2, which is
// ~gain^2/4 for small gains. The default ki = gain^2/4 is below it (overdamped, no oscillation)
// and stays stable when the real, softer response lowers the effective gain.
// With the integral the loop is of type 2: a step in the target overshoots (the summed error must
// return to zero). Consolidation approaches at the rate limit, where nothing is integrated, so the
// overshoot stays of the order of one unclamped step (tests/test_biaxial_stress_servo.cpp).
#pragma once

#include <string>

namespace clump2d {

class StateWriter;
class StateReader;

struct ServoSettings {
  double gain = 0.8;            // fraction of the error removed per step by the stiffness estimate, -
  double integral_gain = -1.0;  // per-step integral gain, -; < 0 means gain^2 / 4
  double max_rate = 20.0;       // largest |strain rate| the servo may impose, 1/s
};

class StressServo {
 public:
  StressServo() = default;
  explicit StressServo(ServoSettings s) : s_(s) {}

  // Strain rate (1/s, compression positive) that drives `measured` towards `target` (both Pa,
  // compression positive), given the stiffness estimate `stiffness` (Pa per unit strain) and the
  // timestep dt (s). Without stiffness (no contacts yet) the servo moves at the rate limit in the
  // direction of the error.
  double rate(double target, double measured, double stiffness, double dt);

  void reset() { sum_ = 0.0; last_rate_ = 0.0; }
  void set_max_rate(double r) { s_.max_rate = r; }  // 1/s; stages may use different limits
  double last_rate() const { return last_rate_; }
  const ServoSettings& settings() const { return s_; }

  void save(StateWriter& w) const;
  void load(StateReader& r, const std::string& name);  // name: the field prefix in refusals

 private:
  ServoSettings s_;
  double sum_ = 0.0;        // integral of the error in steps, Pa
  double last_rate_ = 0.0;  // 1/s
};

}  // namespace clump2d
