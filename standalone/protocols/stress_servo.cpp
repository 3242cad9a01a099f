#include "protocols/stress_servo.hpp"

#include <algorithm>
#include <cmath>

#include "core/state_io.hpp"

namespace clump2d {

double StressServo::rate(double target, double measured, double stiffness, double dt) {
  const double e = target - measured;
  const double max_rate = s_.max_rate;
  if (!(stiffness > 0.0) || !(dt > 0.0)) {
    // Nothing to push against yet: approach at the rate limit, keep no integral.
    last_rate_ = e > 0.0 ? max_rate : (e < 0.0 ? -max_rate : 0.0);
    return last_rate_;
  }
  const double ki = s_.integral_gain >= 0.0 ? s_.integral_gain : 0.25 * s_.gain * s_.gain;
  const double trial_sum = sum_ + e;
  const double unclamped = (s_.gain * e + ki * trial_sum) / (stiffness * dt);
  const double clamped = std::clamp(unclamped, -max_rate, max_rate);
  // Conditional integration: accumulate only while the output is inside the limit, or when the
  // new error would unwind the integral; otherwise the sum winds up during the long rate-limited
  // approach of consolidation and overshoots afterwards.
  if (clamped == unclamped || (e * sum_ < 0.0)) sum_ = trial_sum;
  last_rate_ = clamped;
  return clamped;
}

void StressServo::save(StateWriter& w) const {
  w.f64(sum_);
  w.f64(last_rate_);
}

void StressServo::load(StateReader& r, const std::string& name) {
  sum_ = r.finite_f64(name + ".sum");             // Pa * steps
  last_rate_ = r.finite_f64(name + ".last_rate");  // 1/s
}

}  // namespace clump2d
