#include "protocols/observables.hpp"

#include <algorithm>
#include <cmath>

#include "core/engine.hpp"

namespace clump2d {

void principal(double sxx, double syy, double sxy, double& s1, double& s3) {
  const double c = 0.5 * (sxx + syy);
  const double r = std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
  s1 = c + r;
  s3 = c - r;
}

namespace {
const Wall* find_wall(const Scene& s, const char* name) {
  for (const Wall& w : s.walls)
    if (w.name == name) return &w;
  return nullptr;
}
}  // namespace

bool domain_size(const Scene& s, double& width, double& height) {
  if (s.cell.periodic) {
    width = std::hypot(s.cell.h.xx, s.cell.h.yx);
    height = std::hypot(s.cell.h.xy, s.cell.h.yy);
    return true;
  }
  const Wall *l = find_wall(s, "left"), *r = find_wall(s, "right"), *b = find_wall(s, "bottom"), *t = find_wall(s, "top");
  if (l && r && b && t) {
    width = dot(r->point - l->point, l->normal);
    height = dot(t->point - b->point, b->normal);
    return true;
  }
  width = height = 0.0;
  return false;
}

Observation observe(const Scene& s, std::vector<long long>& scratch) {
  Observation o;
  bool has_domain = domain_size(s, o.width, o.height);
  o.area = s.cell.periodic ? std::fabs(s.cell.h.det()) : o.width * o.height;
  if (o.area > 0.0) {
    // Love-Weber: sigma = (1/A) sum f (x) l with grain-centroid branch vectors, symmetrised (the
    // antisymmetric part is the unbalanced contact torque, zero at equilibrium).
    const Mat2& v = s.contact_virial;
    o.sxx = v.xx / o.area;
    o.syy = v.yy / o.area;
    o.sxy = 0.5 * (v.xy + v.yx) / o.area;
    double total = 0.0;
    for (double a : s.grains.area) total += a;
    o.solid_fraction = total / o.area;
  }
  if (has_domain && !s.cell.periodic) {
    const Wall *l = find_wall(s, "left"), *r = find_wall(s, "right"), *b = find_wall(s, "bottom"), *t = find_wall(s, "top");
    // Force of the grains on a wall is along -normal (pushing it outwards). Mean of the two walls
    // of a pair: one wall alone differs from the other by the net force on the grains (inertia).
    if (o.height > 0) o.sxx_wall = -0.5 * (dot(l->force, l->normal) + dot(r->force, r->normal)) / o.height;
    if (o.width > 0) o.syy_wall = -0.5 * (dot(b->force, b->normal) + dot(t->force, t->normal)) / o.width;
  }
  // An engine that defines the specimen (circular) overrides the domain and the stresses.
  for (const auto& e : s.engines)
    if (const auto* p = dynamic_cast<const Protocol*>(e.get()); p && p->refine_observation(s, o)) {
      has_domain = o.width > 0.0 && o.height > 0.0;
      break;
    }
  const Vec2 ref = strain_reference(s);
  if (has_domain && ref.x > 0 && ref.y > 0) {
    o.eps_xx = -std::log(o.width / ref.x);
    o.eps_yy = -std::log(o.height / ref.y);
    o.eps_a = o.eps_yy;
    // Volumetric strain of the domain: the cell's area, else width x height (box, or the driven
    // ellipse of a circular specimen, whose area is proportional to it).
    const double domain_area = s.cell.periodic ? std::fabs(s.cell.h.det()) : o.width * o.height;
    o.eps_v = (domain_area - ref.x * ref.y) / (ref.x * ref.y);
  }
  {
    double s1, s3;
    principal(o.sxx, o.syy, o.sxy, s1, s3);
    o.p = 0.5 * (s1 + s3);
    o.q = 0.5 * (s1 - s3);
    o.sin_phi = o.p > 0.0 ? o.q / o.p : 0.0;
  }

  o.coordination = coordination_number(s, scratch);
  o.unbalanced = unbalanced_ratio(s);
  o.kinetic = s.kinetic_energy();
  return o;
}

double coordination_number(const Scene& s, std::vector<long long>& scratch) {
  scratch.clear();
  const auto& eg = s.elements.grain;
  const long long ng = static_cast<long long>(s.grains.size());
  for_each_pair_in_order(s.pairs, [&](const ElementPair& p) {
    if (!p.touching) return;
    const long long a = eg[p.a], b = eg[p.b];
    scratch.push_back(std::min(a, b) * ng + std::max(a, b));
  });
  std::sort(scratch.begin(), scratch.end());
  const long long distinct = std::unique(scratch.begin(), scratch.end()) - scratch.begin();
  return ng > 0 ? 2.0 * static_cast<double>(distinct) / static_cast<double>(ng) : 0.0;
}

double load_bearing_coordination(const Scene& s, std::vector<long long>& scratch) {
  const double grain_pairs = coordination_number(s, scratch);
  scratch.clear();
  const long long walls = static_cast<long long>(s.walls.size());
  for (const WallPair& p : s.wall_pairs)
    if (p.touching) scratch.push_back(static_cast<long long>(s.elements.grain[p.element]) * walls + p.wall);
  std::sort(scratch.begin(), scratch.end());
  const long long distinct = std::unique(scratch.begin(), scratch.end()) - scratch.begin();
  const double n = static_cast<double>(s.grains.size());
  return n > 0.0 ? grain_pairs + static_cast<double>(distinct) / n : 0.0;
}

double unbalanced_ratio(const Scene& scene) {
  double contact = 0.0;
  long long n = 0;
  for_each_pair_in_order(scene.pairs, [&](const ElementPair& p) {
    if (p.touching) {
      contact += std::hypot(p.normal_force, p.shear_force);
      ++n;
    }
  });
  for (const WallPair& p : scene.wall_pairs)
    if (p.touching) {
      contact += std::hypot(p.normal_force, p.shear_force);
      ++n;
    }
  const auto& g = scene.grains;
  if (n == 0 || !(contact > 0.0) || g.size() == 0) return 0.0;
  // Over grains free to translate: a blocked grain's net force is its driver's reaction, not an
  // imbalance (the driven layer of a circular specimen carries the confining load).
  double net = 0.0;
  long long free = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if ((g.blocked[i] & 3) == 3) continue;
    net += std::hypot(g.fx[i], g.fy[i]);
    ++free;
  }
  if (free == 0) return 0.0;
  return (net / static_cast<double>(free)) / (contact / static_cast<double>(n));
}

}  // namespace clump2d
