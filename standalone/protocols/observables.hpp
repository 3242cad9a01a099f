// The biaxial test's observables, in the protocols layer (eps_a, sin phi and the wall box found by
// name are the test's vocabulary, not the core's): Love-Weber stress, strains, coordination,
// unbalanced force, solid fraction; the columns of series.csv.
#pragma once

#include <string>
#include <vector>

#include "core/scene.hpp"
#include "protocols/protocol.hpp"

namespace clump2d {

struct Observation {
  double eps_xx = 0, eps_yy = 0;  // logarithmic strain from the reference size, compression positive
  double eps_a = 0;               // axial strain = eps_yy (the y axis is axial)
  double eps_v = 0;               // (A - A_ref) / A_ref, dilation positive
  double sxx = 0, syy = 0, sxy = 0;  // Love-Weber stress, Pa, compression positive
  double p = 0, q = 0, sin_phi = 0;  // (s1 + s3)/2, (s1 - s3)/2, q/p
  double sxx_wall = 0, syy_wall = 0;  // wall force / wall length, Pa (wall box only)
  double coordination = 0;         // grain-grain contacts per grain (distinct touching grain pairs x 2 / N)
  double unbalanced = 0;           // mean |net force| over grains free to translate / mean |element contact force|
  double kinetic = 0;              // J/m
  double solid_fraction = 0;       // sum of grain areas / domain area
  double area = 0;                 // domain area, m^2
  double width = 0, height = 0;    // domain size, m
};

// The domain: the periodic cell, or the box of walls named left/right/bottom/top. Returns false
// (size 0) when the scene has neither (particle-level tests).
bool domain_size(const Scene& scene, double& width, double& height);

// `scratch` is reused between calls (no allocation in steady state).
Observation observe(const Scene& scene, std::vector<long long>& scratch);

// 2 x (distinct touching grain pairs) / number of grains, wall contacts not counted: the series'
// `coordination`. `scratch` is reused.
double coordination_number(const Scene& scene, std::vector<long long>& scratch);

// Contacts per grain, walls included: coordination_number plus the distinct touching grain-wall
// pairs / N (a small box held by its walls is a load-bearing network). Biaxial stage 2's test.
double load_bearing_coordination(const Scene& scene, std::vector<long long>& scratch);

// Below this load_bearing_coordination nothing carries the load. Jammed 2-D discs have a mean of 3
// (mu -> infinity) to 4 (mu = 0) contacts over non-rattlers (isostaticity), non-circular grains
// more; rattlers lower it, not near 1. A collisional gas has << 1, and its unbalanced ratio is small
// only because free grains carry no force. Measured ranges: docs/output-format.md (stage 2).
constexpr double kMinLoadBearingCoordination = 1.0;

// Mean |net force| over grains free to translate (x and y not both blocked) / mean |contact
// force| over touching element and wall contacts (0 when none): the series' `unbalanced` and the
// biaxial protocol's equilibrium criterion.
double unbalanced_ratio(const Scene& scene);

// Principal stresses of a 2x2 symmetric tensor: s1 >= s3.
void principal(double sxx, double syy, double sxy, double& s1, double& s3);

}  // namespace clump2d
