// The circular specimen's stress servo: a cascade, because the stress it must hold (the interior
// Love stress, biaxial_protocol boundary = "circular") answers the driven layer only after waves
// have crossed the specimen (transit time T = R / c, c = sqrt(E / rho_bulk), ~700-1100 steps for
// 400-1000 grains at the paper's stiffness).
//
// A servo on that delayed stress either has a response time much longer than T, and then its
// integral cannot follow the shear's dilation, or it rings. With a response time N = 20 T and the
// integral at gain^2/4 per step, the integral's crossover, sqrt(gain^2 / (4 N)) rad/step, meets
// 2.4-2.8 rad of transit lag: a limit cycle of ~2000 steps (0.6-1.5 MPa about 1 MPa for 2 M steps of
// the 1000-grain circle's consolidation). With the integral scaled to N the consolidation settled,
// but the shear held sigma3 only to 9 % (1000 grains, one seed; docs/shape_study.md).
//
// The cascade (as for any plant with a fast auxiliary measurement):
//   inner loop: the StressServo on the boundary tractions sigma_b (boundary_layer_stress), which
//     answer the layer's motion in the same step, with their own affine stiffness
//     (boundary_layer_stiffness): a wall servo, gains per step;
//   outer loop: the inner target is sigma0 + c, and c integrates the interior's error,
//     c += (sigma0 - sigma_interior) / N per step, N = circular_servo_time transits in steps.
// At rest c is the difference the margin ring's arching makes between the boundary's and the
// interior's stress, and the interior sits at sigma0. The outer crossover, 1/N rad/step times the
// interior's gain on the boundary (1 without an arch, 0.43 in the one arched run measured), meets
// a delay of T = N / circular_servo_time steps: at most 0.05 rad of lag at the default 20.
// Anti-windup: c is held while the inner servo was at its rate limit on the previous step (the
// approach of consolidation). Bounds: -0.9 sigma0 <= c <= 4 sigma0, so that the boundary target
// stays compressive (>= 0.1 sigma0) and a boundary that carries an arch may take 5 sigma0 (the one
// measured needed 2.3 sigma0). A run that starts at the shear stage (--from a consolidated state,
// whose protocol state is not carried over) starts c at the difference measured then.
#pragma once

#include <cmath>

#include "core/math2.hpp"
#include "core/scene.hpp"
#include "protocols/biaxial_measure.hpp"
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
  // A run that starts at the shear stage: the correction starts at the boundary-interior difference
  // measured now (Pa), within its bounds.
  void start_from(const Stress2& interior, const Stress2& boundary, double sigma0);
  void save(StateWriter& w) const;
  void load(StateReader& r);
};

// The correction's bounds, Pa.
inline double correction_floor(double sigma0) { return -0.9 * std::fabs(sigma0); }
inline double correction_ceiling(double sigma0) { return 4.0 * std::fabs(sigma0); }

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
