// The circular specimen's stress servo: a cascade, because the stress it must hold (the interior
// Love stress, biaxial_protocol boundary = "circular") answers the driven layer only after waves
// have crossed the specimen (transit time T = R / c, c = sqrt(E / rho_bulk), ~700-1100 steps for
// 400-1000 grains at the paper's stiffness).
//
// A servo on that delayed stress either has a response time much longer than T, and then its
// integral cannot follow the shear's dilation, or it rings: 20 T with the integral at gain^2/4 per
// step put the integral's crossover where the delay costs a full radian (a limit cycle of ~2000
// steps, 0.6-1.5 MPa about 1 MPa, for 2 M steps of the 1000-grain circle's consolidation); with
// the integral scaled to the response time the consolidation settles but the shear's lateral stress
// then lags by 126 % (docs/shape_study.md).
//
// The cascade (as for any plant with a fast auxiliary measurement):
//   inner loop: the StressServo on the boundary tractions sigma_b (boundary_layer_stress), which
//     answer the layer's motion in the same step, with their own affine stiffness
//     (boundary_layer_stiffness): a wall servo, gains per step;
//   outer loop: the inner target is sigma0 + c, and c integrates the interior's error,
//     c += (sigma0 - sigma_interior) / N per step, N = circular_servo_time transits in steps.
// At rest c is the difference the margin ring's arching makes between the boundary's and the
// interior's stress, and the interior sits at sigma0. The outer crossover 1/N rad/step meets a
// delay of T = N / circular_servo_time steps: 0.05 rad of lag at the default 20.
// Anti-windup: c is held while the inner servo is at its rate limit (the approach of
// consolidation), and |c| <= 4 sigma0.
#pragma once

#include "core/math2.hpp"
#include "core/scene.hpp"
#include "protocols/circular_specimen.hpp"
#include "protocols/stress_servo.hpp"

namespace clump2d {

class StateWriter;
class StateReader;

struct CircularServo {
  // State (checkpointed).
  Vec2 correction{0.0, 0.0};  // Pa per axis: the inner loop's target minus sigma0
  double response_steps = 1.0;  // N, steps of the outer loop's time constant

  void reset() { correction = {0.0, 0.0}; }
  void save(StateWriter& w) const;
  void load(StateReader& r);
};

// One axis of the cascade: updates `correction` (Pa) from the interior stress and returns the
// inner servo's strain rate (1/s, compression positive) towards sigma0 + correction on the boundary
// stress. Stresses in Pa, compression positive; stiffness in Pa per unit strain; dt in s.
double cascade_rate(StressServo& inner, double& correction, double sigma0, double interior, double boundary,
                    double boundary_stiffness, double dt, double response_steps);

// dsigma_b,ii / deps_ii (Pa) of the boundary tractions when the layer moves with a strain eps_ii
// and the interior grains stay: (1/A_b) sum over layer-interior contacts (kn n_i^2 + ks t_i^2)
// (x_layer - c)_i (x_c - c)_i, A_b as in boundary_layer_stress. The first response, an upper bound
// of the real one (the interior yields), as the wall servo's stiffness.
Vec2 boundary_layer_stiffness(const Scene& s, const CircularSpecimen& sp);

// The outer loop's time constant in steps: `transits` x R / sqrt(E / rho_bulk) / dt, with E the
// mean affine stiffness of the specimen's contact network; at least 1.
double specimen_response_steps(const Scene& s, const CircularSpecimen& sp, double transits);

}  // namespace clump2d
