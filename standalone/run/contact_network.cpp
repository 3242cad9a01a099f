#include "run/contact_network.hpp"

#include <cmath>
#include <limits>

#include "core/contact_model.hpp"

namespace clump2d {

ContactNetwork contact_network(const Scene& s) {
  const auto& el = s.elements;
  // The first contact law's friction limit (a scene lists one law; none listed: no limit).
  const ContactModel* law = nullptr;
  for (const ContactModel* m : contact_models(s))
    if (!std::isnan(m->slip_limit(s, 1.0, false))) {
      law = m;
      break;
    }
  ContactNetwork c;
  auto add = [&](Vec2 from, Vec2 to, Vec2 n, double fn, double fs, double overlap, int a, int b, int w) {
    c.from.push_back(from);
    c.to.push_back(to);
    c.normal.push_back(n);
    c.fn.push_back(fn);
    c.fs.push_back(fs);
    c.overlap.push_back(overlap);
    c.element_a.push_back(a);
    c.element_b.push_back(b);
    c.grain_a.push_back(el.grain[static_cast<std::size_t>(a)]);
    c.grain_b.push_back(b >= 0 ? el.grain[static_cast<std::size_t>(b)] : -1);
    c.wall.push_back(w);
    const double limit = law ? law->slip_limit(s, fn, w >= 0) : std::numeric_limits<double>::quiet_NaN();
    c.friction_limit.push_back(limit);
    // At the limit the law set |Fs| to it (or rescaled the vector to it): a relative 1e-9 covers
    // the rounding of that product.
    c.sliding.push_back(law && std::fabs(fs) >= limit * (1.0 - 1e-9) ? 1 : 0);
  };
  for_each_pair_in_order(s.pairs, [&](const ElementPair& p) {
    if (!p.touching) return;
    const auto a = static_cast<std::size_t>(p.a), b = static_cast<std::size_t>(p.b);
    const Vec2 pa{el.wx[a], el.wy[a]};
    const Vec2 pb = Vec2{el.wx[b], el.wy[b]} + s.image_offset(p.image_x, p.image_y);
    const double dist = norm(pb - pa);
    const Vec2 n = dist > 0.0 ? (1.0 / dist) * (pb - pa) : Vec2{1.0, 0.0};
    add(pa, pb, n, p.normal_force, p.shear_force, el.radius[a] + el.radius[b] - dist, p.a, p.b, -1);
  });
  for (const WallPair& p : s.wall_pairs) {
    if (!p.touching) continue;
    const auto e = static_cast<std::size_t>(p.element);
    const Wall& w = s.walls[static_cast<std::size_t>(p.wall)];
    const Vec2 centre{el.wx[e], el.wy[e]};
    const double gap = dot(centre - w.point, w.normal);
    add(centre - gap * w.normal, centre, w.normal, p.normal_force, p.shear_force, el.radius[e] - gap, p.element, -1, p.wall);
  }
  return c;
}

}  // namespace clump2d
