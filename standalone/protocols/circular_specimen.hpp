// The circular specimen of the biaxial test (biaxial_protocol boundary = "circular"; the seed
// paper's section 4 "circular assemblies"): an open disc of grains whose outer layer is driven by a
// prescribed homogeneous strain-rate field and whose stress is the Love average over an interior
// measurement circle. Geometry, layer selection, driving and measurements, straight from the
// Scene's arrays. Compression positive; 2-D quantities per unit thickness.
//
// Kinematics. The driven boundary deforms homogeneously: x - c = F (X - c) for every layer grain,
// with F integrated from the protocol's velocity gradient L exactly as the integrator moves the
// grains, F_{n+1} = (I + L_n dt) F_n. `sel` is F at the moment the layer was selected; the layer and
// the measurement circle are defined in the configuration of that moment, X = sel F^-1 (x - c):
//   layer:       |X| > radius - layer * d_max          (x, y of these grains blocked, driven)
//   measurement: |X| < radius - (layer + margin) * d_max (grain centroids; an ellipse once sheared)
// with `radius` the specimen's outer radius at selection (max over grains of |x - c| + bounding
// radius) and d_max the largest area-equivalent grain diameter.
#pragma once

#include <cstdint>
#include <vector>

#include "core/contact_kinematics.hpp"
#include "core/math2.hpp"
#include "core/scene.hpp"
#include "protocols/biaxial_measure.hpp"

namespace clump2d {

class StateWriter;
class StateReader;

struct CircularSpecimen {
  // Settings (multiples of d_max).
  double layer = 1.0;   // thickness of the driven outer layer
  double margin = 1.0;  // gap between the layer and the measurement circle
  // Geometry.
  Vec2 centre{0.0, 0.0};        // m, fixed point of the strain-rate field
  double radius = 0.0;          // m, outer radius at selection (at setup before any selection)
  double d_max = 0.0;           // m, largest area-equivalent grain diameter
  double setup_radius = 0.0;    // m, outer radius at setup: the strain columns' reference size / 2
  Mat2 F = Mat2::identity();    // deformation of the boundary since setup
  Mat2 sel = Mat2::identity();  // F when the layer was selected
  bool selected = false;        // the layer exists (after compaction)
  int layer_grains = 0;

  double measure_radius() const { return radius - (layer + margin) * d_max; }  // m, selection frame
  // Deformation since selection, and the reference position of a point (selection frame).
  Mat2 since_selection() const { return F * sel.inverse(); }
  Vec2 reference(const Scene& s, std::size_t g) const {
    return since_selection().inverse() * Vec2{s.grains.x[g] - centre.x, s.grains.y[g] - centre.y};
  }
  double measure_area() const {  // m^2, the measurement ellipse
    const double r = measure_radius();
    return M_PI * r * r * since_selection().det();
  }
  bool in_measurement(const Scene& s, std::size_t g) const { return norm(reference(s, g)) < measure_radius(); }
  bool in_layer(const Scene& s, std::size_t g) const { return no_mutual_contacts(s.grains.blocked[g]); }

  void save(StateWriter& w) const;
  void load(StateReader& r);
};

// Outer radius (m) of the grains about `centre`: max over grains of |x_g - c| + bounding radius.
double outer_radius(const Scene& s, Vec2 centre);

// Centre (area-weighted mean centroid), outer radius, d_max; F = sel = I, no layer.
void init_specimen(const Scene& s, CircularSpecimen& sp);

// Selects the outer layer in the current configuration (radius := outer radius now, sel := F):
// blocks x and y of the layer grains and marks them kNoMutualContacts (no contacts among them from the
// next collider rebuild, which it forces), frees x and y of every other grain; rotation is left
// free for all (see protocols/circular_boundary.cpp). Returns the number of layer grains.
// book_energy: mid-run, the energy that leaves with the layer (its grains' kinetic energy, its inner
// contacts' springs) is booked as negative boundary work; false before the first step, whose
// ledger starts from the state as it is then.
int select_layer(Scene& s, CircularSpecimen& sp, bool book_energy);

// Sets the velocity of every layer grain to L (x - c), m/s.
void drive_layer(Scene& s, const CircularSpecimen& sp, const Mat2& L);

// Love average over the grains whose centroid lies in the measurement circle,
//   sigma = -(1/A_meas) sum_{g inside} sum_{contacts of g} f_g (x) (x_c - x_g),
// f_g the force on g at contact point x_c, symmetrised; with `kinetic`, plus (1/A) sum m v (x) v
// over the same grains (v relative to the affine field L (x - c)). Pa.
Stress2 interior_love_stress(const Scene& s, const CircularSpecimen& sp, bool kinetic, const Mat2& L);

// The same tensor from the forces the driven layer exerts on the interior grains (the boundary
// tractions): sigma = -(1/A_b) sum_{layer-interior contacts} f_int (x) (x_c - c), with A_b the
// area of the ellipse through those contact points (radius: mean |X_c| weighted by |f|). Pa.
Stress2 boundary_layer_stress(const Scene& s, const CircularSpecimen& sp);

// Every touching contact between a driven-layer grain and an interior grain, in pair order:
// fn(pair, frame, a_in_layer, xc), xc the contact point minus the centre (m).
template <class Fn>
void for_each_layer_contact(const Scene& s, const CircularSpecimen& sp, Fn&& fn) {
  for_each_pair_in_order(s.pairs, [&](const ElementPair& p) {
    if (!p.touching) return;
    const int ga = s.elements.grain[p.a], gb = s.elements.grain[p.b];
    const bool la = sp.in_layer(s, ga), lb = sp.in_layer(s, gb);
    if (la == lb) return;
    Vec2 image;
    const Vec2 sep = pair_separation(s, p, image);
    const double d = norm(sep);
    if (!(d > 0.0)) return;
    const PairFrame f = pair_frame(s, p, sep, image, d);
    fn(p, f, la, Vec2{s.grains.x[ga], s.grains.y[ga]} + f.arm_a - sp.centre);
  });
}

// The ellipse through the layer's contacts: its radius is the contacts' reference distance from
// the centre (selection frame) weighted by their force.
struct LayerContactEllipse {
  explicit LayerContactEllipse(const CircularSpecimen& sp) : sp_(sp), back_(sp.since_selection().inverse()) {}
  void add(double force, Vec2 xc) {  // N/m, m
    wr_ += force * norm(back_ * xc);
    w_ += force;
  }
  double area() const {  // m^2; 0 without any force
    if (!(w_ > 0.0)) return 0.0;
    const double r = wr_ / w_;
    return M_PI * r * r * sp_.since_selection().det();
  }

 private:
  const CircularSpecimen& sp_;
  Mat2 back_;
  double wr_ = 0.0, w_ = 0.0;
};

// Affine stiffness dsigma_ii/deps_ii (Pa) of the specimen's touching pairs over its area, as
// servo_stiffness for the periodic cell.
Vec2 specimen_affine_stiffness(const Scene& s, const CircularSpecimen& sp);

// Sum of grain areas inside the measurement circle / its area.
double measured_solid_fraction(const Scene& s, const CircularSpecimen& sp);

}  // namespace clump2d
