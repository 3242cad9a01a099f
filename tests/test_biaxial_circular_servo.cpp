// The circular specimen's cascade servo (protocols/circular_servo.hpp) on a model of its plant,
// one axis, strains compression positive:
//   u   the driven layer's strain,             u_{n+1} = u_n + rate_n dt
//   w   the interior's strain, lagging u,      w_{n+1} = w_n + (u_n - w_n) / kLag
//   sigma_b = kKb (u - w) + kE w               the boundary tractions: at once, stiff (kKb)
//   sigma_i = arch kE w_{n - kDelay}           the interior: late, and shielded by the margin
//                                              ring's arch (arch < 1; 0.43 in the one arched
//                                              run measured, high seed 1 at 400 grains)
// At rest sigma_b = sigma_i / arch: holding the interior at sigma0 needs the boundary at
// sigma0 / arch, i.e. the outer correction c = sigma0 (1 / arch - 1). In shear the arch gives way
// (the boundary and interior stresses meet by eps_a ~ 4 %): a drifting arch is the outer loop's
// ramp, which an integrator follows with a lag.
// The servo before the cascade (the interior stress, stiffness N E, integral gain^2/4 per step)
// rings on the same plant, as the 1000-grain circle's consolidation did (0.6-1.5 MPa for 2 M steps).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "protocols/circular_servo.hpp"
#include "state_patch_util.hpp"

using namespace clump2d;

namespace {
constexpr double kE = 1e9, kKb = 20.0 * kE, kDt = 1e-6, kSigma0 = 1e6;  // Pa, Pa, s, Pa
constexpr double kArch = 0.4, kLag = 100.0;
constexpr int kDelay = 100, kSteps = 100000, kTail = 10000;  // steps; kTail: the window read at the end
constexpr double kN = 20.0 * kDelay;  // circular_servo_time = 20 transits

struct Plant {
  double arch = kArch;
  double u = 0.0, w = 0.0;
  std::vector<double> past = std::vector<double>(kDelay + 1, 0.0);  // w of the last kDelay + 1 steps
  int n = 0;
  double boundary() const { return kKb * (u - w) + kE * w; }
  double interior() const { return arch * kE * past[(n + 1) % (kDelay + 1)]; }  // w of step n - kDelay
  void step(double rate) {
    const double w_next = w + (u - w) / kLag;
    u += rate * kDt;
    w = w_next;
    past[++n % (kDelay + 1)] = w;
  }
};

struct Tail {
  int steps = kSteps;       // of the run
  double worst = 0.0;       // largest |sigma_i / sigma0 - 1| over its last kTail steps
  double lo = 1e300, hi = -1e300;
  int sign_changes = 0;     // of sigma_i - sigma0 over the same steps
  double last = 0.0;
  void add(int i, double interior) {
    if (i < steps - kTail) return;
    const double e = interior / kSigma0 - 1.0;
    worst = std::max(worst, std::fabs(e));
    lo = std::min(lo, e);
    hi = std::max(hi, e);
    if (e * last < 0.0) ++sign_changes;
    if (e != 0.0) last = e;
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
  std::printf("cascade: worst interior error over the last 10000 steps %.3g, correction %.4g Pa\n", tail.worst, c);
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
  std::printf("direct servo: interior error over the last 10000 steps from %.3g to %.3g, %d sign changes\n", tail.lo,
              tail.hi, tail.sign_changes);
  // A cycle, not a slow or offset approach: the error swings through zero with an amplitude of
  // 10 % or more on either side.
  EXPECT_GE(tail.sign_changes, 4);
  EXPECT_LT(tail.lo, -0.1);
  EXPECT_GT(tail.hi, 0.1);
}

TEST(BiaxialCircularServo, CascadeFollowsAnArchThatGivesWay) {
  StressServo inner(settings());
  Plant p;
  Tail tail;
  tail.steps = 150000;
  double c = 0.0, worst_while_drifting = 0.0;
  constexpr int kSettle = 40000, kDrift = 50000;  // steps: the arch goes from 0.4 to 1 over kDrift
  for (int i = 0; i < tail.steps; ++i) {
    if (i >= kSettle) p.arch = std::min(1.0, kArch + (1.0 - kArch) * (i - kSettle) / kDrift);
    p.step(cascade_rate(inner, c, kSigma0, p.interior(), p.boundary(), kKb, kDt, kN));
    if (i >= kSettle) worst_while_drifting = std::max(worst_while_drifting, std::fabs(p.interior() / kSigma0 - 1.0));
    tail.add(i, p.interior());
  }
  std::printf("drifting arch: worst interior error while it gives way %.3g, at the end %.3g, correction %.4g Pa\n",
              worst_while_drifting, tail.worst, c);
  // The outer loop is an integrator of gain arch / N per step behind a ramp of its target: it lags
  // by N / arch times the ramp, here 2000 / 0.4 x 1.5 sigma0 / 50000 = 15 % of sigma0 as the arch
  // starts to give way (the real specimen: N ~ 2e4 steps, the arch gone over ~2e5 steps of shear).
  EXPECT_LT(worst_while_drifting, 0.16);
  EXPECT_LT(tail.worst, 1e-3);
  EXPECT_NEAR(c, 0.0, 1e-2 * kSigma0);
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
  // An interior above the target: the boundary's target stays compressive (c >= -0.9 sigma0).
  c = 0.0;
  for (int i = 0; i < 100; ++i) cascade_rate(free_inner, c, kSigma0, 2.0 * kSigma0, kSigma0 + c, kKb, kDt, 10.0);
  EXPECT_DOUBLE_EQ(c, -0.9 * kSigma0);
  // A run that starts at shear: c starts at the boundary-interior difference, within the bounds.
  CircularServo cs;
  cs.start_from(Stress2{1e6, 1e6, 0.0}, Stress2{2.3e6, 9e6, 0.0}, kSigma0);
  EXPECT_DOUBLE_EQ(cs.correction.x, 1.3e6);
  EXPECT_DOUBLE_EQ(cs.correction.y, 4.0 * kSigma0);
}

// The checkpointed correction and response time: a saved NaN correction would hold the boundary
// target at NaN for the rest of the run, and an infinite N would freeze the correction; both are
// refused at load.
TEST(BiaxialCircularServo, LoadRefusesANonFiniteCorrectionOrResponseTime) {
  CircularServo saved;
  saved.correction = {1.3e6, 0.2e6};
  saved.response_steps = 2.0e4;
  CircularServo loaded;
  auto load = [&](std::size_t offset, double value) {
    return test::load_patched([&](StateWriter& w) { saved.save(w); }, offset, value, [&](StateReader& r) { loaded.load(r); });
  };
  EXPECT_EQ(load(0, 1.3e6), "");
  EXPECT_NE(load(0, std::numeric_limits<double>::quiet_NaN()).find("circular_servo.correction.x is not finite"), std::string::npos);
  EXPECT_NE(load(8, std::numeric_limits<double>::infinity()).find("circular_servo.correction.y is not finite"), std::string::npos);
  EXPECT_NE(load(16, std::numeric_limits<double>::infinity()).find("circular_servo.response_steps is not finite"), std::string::npos);
}
