// StressServo on the linear plant it is designed for, sigma_{n+1} = sigma_n + E rate_n dt + D
// (E the stiffness the servo is told, D a disturbance per step, as the axial loading pushes the
// lateral stress in shear). Analytic expectations of the discrete loop:
//  - P only (ki = 0): e_{n+1} = (1 - g) e_n - D, so the error settles at -D / g;
//  - P + I: the integral removes the steady error (e -> 0), S -> -D / ki;
//  - P only approaches a step monotonically for g <= 1 (e_{n+1} = (1 - g) e_n); with the integral
//    the loop is of type 2 and a step in the error must overshoot (the summed error has to return
//    to zero), but it converges;
//  - the rate never exceeds the limit, and a long clamped approach (consolidation) does not wind
//    the integral up: the overshoot stays of the order of the last unclamped step, E max_rate dt.
#include <gtest/gtest.h>

#include <cmath>

#include "protocols/stress_servo.hpp"

using namespace clump2d;

namespace {
constexpr double kE = 1e9, kDt = 1e-6, kTarget = 1e6;  // Pa, s, Pa

// Runs n steps from sigma0; returns the final stress, records the largest overshoot above target.
double run(StressServo& s, double sigma, int n, double disturbance, double* overshoot = nullptr,
           double* max_rate = nullptr) {
  for (int i = 0; i < n; ++i) {
    const double r = s.rate(kTarget, sigma, kE, kDt);
    if (max_rate) *max_rate = std::max(*max_rate, std::fabs(r));
    sigma += kE * r * kDt + disturbance;
    if (overshoot) *overshoot = std::max(*overshoot, sigma - kTarget);
  }
  return sigma;
}
}  // namespace

TEST(BiaxialStressServo, ProportionalOnlyKeepsTheAnalyticSteadyError) {
  ServoSettings st;
  st.gain = 0.5;
  st.integral_gain = 0.0;
  st.max_rate = 1e9;
  StressServo s(st);
  const double d = -100.0;  // Pa per step
  const double sigma = run(s, kTarget, 200, d);
  EXPECT_NEAR(kTarget - sigma, -d / st.gain, 1e-6);
}

TEST(BiaxialStressServo, IntegralRemovesTheSteadyError) {
  ServoSettings st;
  st.gain = 0.8;  // integral gain defaults to gain^2 / 4
  st.max_rate = 1e9;
  StressServo s(st);
  const double d = -100.0;
  const double sigma = run(s, kTarget, 2000, d);
  EXPECT_NEAR(sigma, kTarget, 1e-6);
}

TEST(BiaxialStressServo, StepResponse) {
  for (double g : {0.05, 0.5, 0.8}) {
    ServoSettings st;
    st.gain = g;
    st.max_rate = 1e9;
    st.integral_gain = 0.0;
    StressServo p(st);
    double over = -1e300;
    run(p, 0.5 * kTarget, 5000, 0.0, &over);
    EXPECT_LE(over, 1e-9 * kTarget) << "P only, gain " << g;  // monotone
    st.integral_gain = -1.0;  // default gain^2 / 4
    StressServo pi(st);
    const double sigma = run(pi, 0.5 * kTarget, 20000, 0.0);
    EXPECT_NEAR(sigma, kTarget, 1e-3) << "PI, gain " << g;
  }
}

TEST(BiaxialStressServo, RateLimitAndNoWindUp) {
  ServoSettings st;
  st.gain = 0.8;
  st.max_rate = 1.0;  // 1/s: the approach from zero takes 1e6 Pa / (E * 1 * dt) = 1000 steps
  StressServo s(st);
  double over = -1e300, max_rate = 0.0;
  const double sigma = run(s, 0.0, 3000, 0.0, &over, &max_rate);
  EXPECT_LE(max_rate, 1.0);
  EXPECT_NEAR(sigma, kTarget, 1e-3);
  // Had the integral accumulated the ~1000 clamped errors (~5e8 Pa in total), the overshoot would
  // be of order the target; conditional integration keeps it below E max_rate dt = 1e3 Pa.
  EXPECT_LE(over, kE * st.max_rate * kDt);
  // Without stiffness the servo moves at the limit towards the target.
  StressServo t(st);
  EXPECT_EQ(t.rate(kTarget, 0.0, 0.0, kDt), 1.0);
  EXPECT_EQ(t.rate(kTarget, 2 * kTarget, 0.0, kDt), -1.0);
}
