#include "protocols/circular_specimen.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "core/contact_kinematics.hpp"
#include "core/state_io.hpp"

namespace clump2d {

namespace {
double grain_bounding_radius(const Scene& s, std::size_t g) {
  const auto& el = s.elements;
  double r = 0.0;
  const int e0 = s.grains.first_element[g], e1 = e0 + s.grains.element_count[g];
  for (int e = e0; e < e1; ++e)
    r = std::max(r, std::hypot(el.wx[e] - s.grains.x[g], el.wy[e] - s.grains.y[g]) + el.radius[e]);
  return r;
}
}  // namespace

void CircularSpecimen::save(StateWriter& w) const {
  for (double v : {layer, margin, centre.x, centre.y, radius, d_max, setup_radius, F.xx, F.xy, F.yx, F.yy, sel.xx, sel.xy,
                   sel.yx, sel.yy})
    w.f64(v);
  w.i64(selected ? 1 : 0);
  w.i64(layer_grains);
}

void CircularSpecimen::load(StateReader& r) {
  const std::pair<double*, const char*> fields[] = {
      {&layer, "layer"},       {&margin, "margin"},   {&centre.x, "centre.x"}, {&centre.y, "centre.y"},
      {&radius, "radius"},     {&d_max, "d_max"},     {&setup_radius, "setup_radius"}, {&F.xx, "F.xx"},
      {&F.xy, "F.xy"},         {&F.yx, "F.yx"},       {&F.yy, "F.yy"},         {&sel.xx, "sel.xx"},
      {&sel.xy, "sel.xy"},     {&sel.yx, "sel.yx"},   {&sel.yy, "sel.yy"}};
  for (const auto& [v, name] : fields) *v = r.finite_f64(std::string("circular_specimen.") + name);
  selected = r.i64() != 0;
  layer_grains = static_cast<int>(r.i64_in(0, std::numeric_limits<int>::max(), "circular_specimen.layer_grains"));
}

double outer_radius(const Scene& s, Vec2 centre) {
  double r = 0.0;
  for (std::size_t g = 0; g < s.grains.size(); ++g)
    r = std::max(r, std::hypot(s.grains.x[g] - centre.x, s.grains.y[g] - centre.y) + grain_bounding_radius(s, g));
  return r;
}

void init_specimen(const Scene& s, CircularSpecimen& sp) {
  const auto& g = s.grains;
  double ax = 0.0, ay = 0.0, a = 0.0, dmax = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    ax += g.area[i] * g.x[i];
    ay += g.area[i] * g.y[i];
    a += g.area[i];
    dmax = std::max(dmax, std::sqrt(4.0 * g.area[i] / M_PI));
  }
  sp.centre = a > 0.0 ? Vec2{ax / a, ay / a} : Vec2{0.0, 0.0};
  sp.d_max = dmax;
  sp.radius = sp.setup_radius = outer_radius(s, sp.centre);
  sp.F = sp.sel = Mat2::identity();
  sp.selected = false;
  sp.layer_grains = 0;
}

int select_layer(Scene& s, CircularSpecimen& sp, bool book_energy) {
  sp.sel = sp.F;
  sp.radius = outer_radius(s, sp.centre);
  const double inner = sp.radius - sp.layer * sp.d_max;
  int n = 0;
  double grabbed_kinetic = 0.0;  // J/m
  for (std::size_t g = 0; g < s.grains.size(); ++g) {
    const double r = std::hypot(s.grains.x[g] - sp.centre.x, s.grains.y[g] - sp.centre.y);
    if (r > inner) {
      // Translation kinetic energy a grain has when the driver takes it over leaves the books
      // (kinetic energy counts free DOFs only): the boundary takes it away.
      if (!(s.grains.blocked[g] & kBlockedTranslation))
        grabbed_kinetic += 0.5 * s.grains.mass[g] * (s.grains.vx[g] * s.grains.vx[g] + s.grains.vy[g] * s.grains.vy[g]);
      s.grains.blocked[g] |= kBlockedTranslation | kNoMutualContacts;
      ++n;
    } else {
      s.grains.blocked[g] &= static_cast<std::uint8_t>(~(kBlockedTranslation | kNoMutualContacts));
    }
  }
  // Contacts inside the layer leave the simulation (scene.hpp, kNoMutualContacts): both grains move
  // as prescribed whatever force they feel, so their mutual springs would only store the prescribed
  // strain (at the sides of a ring under axial compression the hoop overlap grows as eps * d, ~4 mm
  // at 20 % on 20 mm grains: more than the smaller radius) and do nothing to the specimen. The
  // collider drops them at its next rebuild, forced here. Their springs' energy (linear springs, the scene's kn,
  // ks) leaves with them, through the boundary: booked as negative boundary work, as the grabbed
  // grains' kinetic energy, so that the ledger still closes (160-grain test specimen: 0.45 and
  // 7.8 J/m against 1280 J/m of boundary work; without the kinetic part the ledger was 1.2 % off).
  double released = 0.0;  // J/m
  const auto& gb = s.grains.blocked;
  for_each_pair_in_order(s.pairs, [&](const ElementPair& p) {
    if (!p.touching) return;
    const int ga = s.elements.grain[p.a], gc = s.elements.grain[p.b];
    if (!mutually_excluded(gb[ga], gb[gc])) return;
    if (s.stiffness.kn > 0.0) released += 0.5 * p.normal_force * p.normal_force / s.stiffness.kn;
    if (s.stiffness.ks > 0.0) released += 0.5 * p.shear_force * p.shear_force / s.stiffness.ks;
  });
  if (book_energy) s.energy.boundary_work -= released + grabbed_kinetic;
  s.pairs_valid = false;
  sp.selected = true;
  sp.layer_grains = n;
  return n;
}

void drive_layer(Scene& s, const CircularSpecimen& sp, const Mat2& L) {
  auto& g = s.grains;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if ((g.blocked[i] & 3) != 3) continue;
    const Vec2 v = L * Vec2{g.x[i] - sp.centre.x, g.y[i] - sp.centre.y};
    g.vx[i] = v.x;
    g.vy[i] = v.y;
  }
}

Stress2 interior_love_stress(const Scene& s, const CircularSpecimen& sp, bool kinetic, const Mat2& L) {
  Stress2 out;
  const double area = sp.measure_area();
  if (!(area > 0.0)) return out;
  const std::size_t ng = s.grains.size();
  // Membership per grain once (the pair loop asks twice per pair).
  thread_local std::vector<std::uint8_t> inside;
  inside.assign(ng, 0);
  for (std::size_t g = 0; g < ng; ++g) inside[g] = sp.in_measurement(s, g) ? 1 : 0;
  double xx = 0.0, xy = 0.0, yx = 0.0, yy = 0.0;
  for_each_pair_in_order(s.pairs, [&](const ElementPair& p) {
    if (!p.touching) return;
    const int ga = s.elements.grain[p.a], gb = s.elements.grain[p.b];
    if (!inside[ga] && !inside[gb]) return;
    Vec2 image;
    const Vec2 sep = pair_separation(s, p, image);
    const double d = norm(sep);
    if (!(d > 0.0)) return;
    const PairFrame f = pair_frame(s, p, sep, image, d);
    const Vec2 fb = p.normal_force * f.n + p.shear_force * f.t;  // on b; -fb on a
    // -f_g (x) arm_g for each measured grain: a gets -(-fb) (x) arm_a, b gets -fb (x) arm_b.
    if (inside[ga]) {
      xx += fb.x * f.arm_a.x;
      xy += fb.x * f.arm_a.y;
      yx += fb.y * f.arm_a.x;
      yy += fb.y * f.arm_a.y;
    }
    if (inside[gb]) {
      xx -= fb.x * f.arm_b.x;
      xy -= fb.x * f.arm_b.y;
      yx -= fb.y * f.arm_b.x;
      yy -= fb.y * f.arm_b.y;
    }
  });
  if (kinetic) {
    const auto& g = s.grains;
    for (std::size_t i = 0; i < ng; ++i) {
      if (!inside[i]) continue;
      const Vec2 v = Vec2{g.vx[i], g.vy[i]} - L * Vec2{g.x[i] - sp.centre.x, g.y[i] - sp.centre.y};
      xx += g.mass[i] * v.x * v.x;
      yy += g.mass[i] * v.y * v.y;
      xy += g.mass[i] * v.x * v.y;
      yx += g.mass[i] * v.x * v.y;
    }
  }
  out.xx = xx / area;
  out.yy = yy / area;
  out.xy = 0.5 * (xy + yx) / area;
  return out;
}

Stress2 boundary_layer_stress(const Scene& s, const CircularSpecimen& sp) {
  Stress2 out;
  LayerContactEllipse ellipse(sp);
  double xx = 0.0, xy = 0.0, yx = 0.0, yy = 0.0;
  for_each_layer_contact(s, sp, [&](const ElementPair& p, const PairFrame& f, bool a_in_layer, Vec2 xc) {
    const Vec2 fb = p.normal_force * f.n + p.shear_force * f.t;
    const Vec2 f_int = a_in_layer ? fb : -1.0 * fb;  // force on the interior grain
    xx -= f_int.x * xc.x;
    xy -= f_int.x * xc.y;
    yx -= f_int.y * xc.x;
    yy -= f_int.y * xc.y;
    ellipse.add(norm(fb), xc);
  });
  const double area = ellipse.area();
  if (!(area > 0.0)) return out;
  out.xx = xx / area;
  out.yy = yy / area;
  out.xy = 0.5 * (xy + yx) / area;
  return out;
}

Vec2 specimen_affine_stiffness(const Scene& s, const CircularSpecimen& sp) {
  const double kn = s.stiffness.kn, ks = s.stiffness.ks;
  const double r = sp.radius;
  const double area = M_PI * r * r * sp.since_selection().det();
  if (!(area > 0.0)) return {0.0, 0.0};
  double exx = 0.0, eyy = 0.0;
  const auto& gr = s.grains;
  const auto& el = s.elements;
  for_each_pair_in_order(s.pairs, [&](const ElementPair& p) {
    if (!p.touching) return;
    Vec2 image;
    const Vec2 sep = pair_separation(s, p, image);
    const double d = norm(sep);
    if (!(d > 0.0)) return;
    const double nx = sep.x / d, ny = sep.y / d;
    const int ga = el.grain[p.a], gb = el.grain[p.b];
    const double lx = gr.x[gb] - gr.x[ga], ly = gr.y[gb] - gr.y[ga];
    exx += (kn * nx * nx + ks * ny * ny) * lx * lx;
    eyy += (kn * ny * ny + ks * nx * nx) * ly * ly;
  });
  return {exx / area, eyy / area};
}

double measured_solid_fraction(const Scene& s, const CircularSpecimen& sp) {
  const double area = sp.measure_area();
  if (!(area > 0.0)) return 0.0;
  double a = 0.0;
  for (std::size_t g = 0; g < s.grains.size(); ++g)
    if (sp.in_measurement(s, g)) a += s.grains.area[g];
  return a / area;
}

}  // namespace clump2d
