#include "core/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/grain_fields.hpp"
#include "core/scene.hpp"

namespace clump2d {

namespace {

// out[i] = in[order[i]] for one per-grain array.
template <class T>
void permute(std::vector<T>& v, const std::vector<int>& order) {
  std::vector<T> out(v.size());
  for (std::size_t i = 0; i < order.size(); ++i) out[i] = v[static_cast<std::size_t>(order[i])];
  v.swap(out);
}

}  // namespace

int spatial_band_count(std::size_t grains, double width, double height) {
  if (grains == 0 || !(width > 0.0) || !(height > 0.0)) return 1;
  const double spacing = std::sqrt(width * height / static_cast<double>(grains));
  return std::max(1, static_cast<int>(std::lround(height / spacing)));
}

std::vector<int> order_grains_spatially(Scene& s) {
  GrainArrays& gr = s.grains;
  const std::size_t G = gr.size();
  std::vector<int> order(G);
  std::iota(order.begin(), order.end(), 0);
  if (G == 0) return order;

  // Reduced coordinates (u, v) in [0, 1) of the centroids, and the domain's extent.
  std::vector<double> u(G), v(G);
  double width = 0.0, height = 0.0;
  if (s.cell.periodic) {
    const Mat2 hinv = s.cell.h.inverse();
    for (std::size_t g = 0; g < G; ++g) {
      const Vec2 r = hinv * Vec2{gr.x[g], gr.y[g]};
      u[g] = r.x - std::floor(r.x);
      v[g] = r.y - std::floor(r.y);
    }
    // Band height measured across the bands: the distance between the cell's x edges.
    const double area = std::fabs(s.cell.h.det());
    height = area / std::hypot(s.cell.h.xx, s.cell.h.yx);
    width = area / height;
  } else {
    const auto [x0, x1] = std::minmax_element(gr.x.begin(), gr.x.end());
    const auto [y0, y1] = std::minmax_element(gr.y.begin(), gr.y.end());
    width = *x1 - *x0;
    height = *y1 - *y0;
    for (std::size_t g = 0; g < G; ++g) {
      u[g] = width > 0.0 ? (gr.x[g] - *x0) / width : 0.0;
      v[g] = height > 0.0 ? (gr.y[g] - *y0) / height : 0.0;
    }
  }
  const int bands = spatial_band_count(G, width, height);
  std::vector<int> band(G);
  for (std::size_t g = 0; g < G; ++g) band[g] = std::min(bands - 1, static_cast<int>(v[g] * bands));
  std::stable_sort(order.begin(), order.end(), [&](int l, int r) {
    const std::size_t a = static_cast<std::size_t>(l), b = static_cast<std::size_t>(r);
    return band[a] != band[b] ? band[a] < band[b] : u[a] < u[b];
  });

  // Elements in the new grain order; old element index -> new.
  const ElementArrays& el = s.elements;
  const std::size_t E = el.size();
  std::vector<int> element_to_new(E, -1);
  ElementArrays ne;
  ne.grain.reserve(E), ne.ox.reserve(E), ne.oy.reserve(E), ne.radius.reserve(E), ne.wx.reserve(E), ne.wy.reserve(E);
  std::vector<int> first(G);
  for (std::size_t i = 0; i < G; ++i) {
    const std::size_t g = static_cast<std::size_t>(order[i]);
    first[i] = static_cast<int>(ne.size());
    for (int e = gr.first_element[g]; e < gr.first_element[g] + gr.element_count[g]; ++e) {
      const std::size_t k = static_cast<std::size_t>(e);
      element_to_new[k] = static_cast<int>(ne.size());
      ne.grain.push_back(static_cast<int>(i));
      ne.ox.push_back(el.ox[k]);
      ne.oy.push_back(el.oy[k]);
      ne.radius.push_back(el.radius[k]);
      ne.wx.push_back(el.wx[k]);
      ne.wy.push_back(el.wy[k]);
    }
  }

  // Every per-grain array (core/grain_fields.hpp), first_element recomputed.
  for (const GrainField& f : grain_fields())
    if (!is_element_layout(f)) visit_field(f, gr, [&order](auto& values) { permute(values, order); });
  gr.first_element = std::move(first);
  s.elements = std::move(ne);

  s.ensure_pair_keys();  // the history rows exist, in step with the lists
  for (std::size_t i = 0; i < s.pairs.size(); ++i) {
    ElementPair& p = s.pairs[i];
    p.a = element_to_new[static_cast<std::size_t>(p.a)];
    p.b = element_to_new[static_cast<std::size_t>(p.b)];
    if (p.a > p.b) flip_pair(p, s.pair_history_row(i), s.history_layout);
  }
  for (WallPair& p : s.wall_pairs) p.element = element_to_new[static_cast<std::size_t>(p.element)];
  sort_pairs(s);
  s.pairs_valid = false;
  return order;
}

}  // namespace clump2d
