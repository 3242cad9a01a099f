// The circular specimen's cascade servo (protocols/circular_servo.hpp) on a model of its plant,
// one axis, strains compression positive:
//   u   the driven layer's strain,             u_{n+1} = u_n + rate_n dt
//   w   the interior's strain, lagging u,      w_{n+1} = w_n + (u_n - w_n) / kLag
//   sigma_b = kKb (u - w) + kE w               the boundary tractions: at once, stiff (kKb)
//   sigma_i = kArch kE w_{n - kDelay}          the interior: late, and shielded by the margin
//                                              ring's arch (kArch < 1; high series 0.4-0.5)
// At rest sigma_b = sigma_i / kArch: holding the interior at sigma0 needs the boundary at
// sigma0 / kArch, i.e. the outer correction c = sigma0 (1 / kArch - 1).
// The servo before the cascade (the interior stress, stiffness N E, integral gain^2/4 per step)
// rings on the same plant, as the 1000-grain circle's consolidation did (0.6-1.5 MPa for 2 M steps).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "protocols/circular_servo.hpp"

using namespace clump2d;

namespace {
constexpr double kE = 1e9, kKb = 20.0 * kE, kDt = 1e-6, kSigma0 = 1e6;  // Pa, Pa, s, Pa
constexpr double kArch = 0.4, kLag = 100.0;
constexpr int kDelay = 100, kSteps = 100000;
constexpr double kN = 20.0 * kDelay;  // circular_servo_time = 20 transits

struct Plant {
  double u = 0.0, w = 0.0;
  std::vector<double> past = std::vector<double>(kDelay + 1, 0.0);  // w of the last kDelay + 1 steps
  int n = 0;
  double boundary() const { return kKb * (u - w) + kE * w; }
  double interior() const { return kArch * kE * past[(n + 1) % (kDelay + 1)]; }  // w of step n - kDelay
  void step(double rate) {
    const double w_next = w + (u - w) / kLag;
    u += rate * kDt;
    w = w_next;
    past[++n % (kDelay + 1)] = w;
  }
};

struct Tail {
  double worst = 0.0;  // largest |sigma_i / sigma0 - 1| over the last 20 delays
  void add(int i, double interior) {
    if (i >= kSteps - 20 * kDelay) worst = std::max(worst, std::fabs(interior / kSigma0 - 1.0));
  }
};

ServoSettings settings() {
  ServoSettings st;
  st.gain = 0.8;
  st.max_rate = 1.0;  // 1/s: consolidate_max_rate
  return st;
}
}  // namespace

TEST(BiaxialCircularServo, CascadeHoldsTheShieldedInteriorAtSigma0) {
  StressServo inner(settings());
  Plant p;
  Tail tail;
  double c = 0.0;
  for (int i = 0; i < kSteps; ++i) {
    p.step(cascade_rate(inner, c, kSigma0, p.interior(), p.boundary(), kKb, kDt, kN));
    tail.add(i, p.interior());
  }
  std::printf("cascade: worst interior error over the last 2000 steps %.3g, correction %.4g Pa\n", tail.worst, c);
  EXPECT_LT(tail.worst, 1e-3);
  EXPECT_NEAR(c, kSigma0 * (1.0 / kArch - 1.0), 1e-2 * kSigma0);
}

TEST(BiaxialCircularServo, TheDirectServoOnTheDelayedInteriorRings) {
  StressServo direct(settings());
  Plant p;
  Tail tail;
  for (int i = 0; i < kSteps; ++i) {
    p.step(direct.rate(kSigma0, p.interior(), kN * kE, kDt));
    tail.add(i, p.interior());
  }
  std::printf("direct servo: worst interior error over the last 2000 steps %.3g\n", tail.worst);
  EXPECT_GT(tail.worst, 0.1);
}

TEST(BiaxialCircularServo, CorrectionHeldAtTheRateLimitAndBounded) {
  StressServo inner(settings());
  double c = 0.0;
  // At the rate limit (a far target, no stiffness yet) the correction does not integrate.
  inner.rate(kSigma0, 0.0, 0.0, kDt);
  cascade_rate(inner, c, kSigma0, 0.0, 0.0, 0.0, kDt, kN);
  EXPECT_EQ(c, 0.0);
  // An interior that never answers: the correction stops at 4 sigma0.
  StressServo free_inner(settings());
  for (int i = 0; i < 100000; ++i) {
    cascade_rate(free_inner, c, kSigma0, 0.0, kSigma0 + c, kKb, kDt, 10.0);
  }
  EXPECT_DOUBLE_EQ(c, 4.0 * kSigma0);
}
