#include "core/scene.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <stdexcept>

#include "core/engine.hpp"
#include "geometry/disc_union.hpp"

namespace clump2d {

Scene::Scene() = default;
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

int Scene::add_grain(const std::vector<Circle>& world_circles, double rho, int type_index) {
  if (world_circles.empty()) throw std::invalid_argument("a grain needs at least one element");
  if (!(rho > 0.0) || !std::isfinite(rho)) throw std::invalid_argument("grain density must be positive");
  const UnionProperties u = disc_union_properties(world_circles);
  const int g = static_cast<int>(grains.size());
  grains.x.push_back(u.centroid_x);
  grains.y.push_back(u.centroid_y);
  grains.theta.push_back(0.0);
  grains.vx.push_back(0.0);
  grains.vy.push_back(0.0);
  grains.omega.push_back(0.0);
  grains.fx.push_back(0.0);
  grains.fy.push_back(0.0);
  grains.torque.push_back(0.0);
  const double m = rho * u.area;          // kg/m
  const double j = rho * u.polar_moment;  // kg m^2/m
  grains.mass.push_back(m);
  grains.inertia.push_back(j);
  grains.inv_mass.push_back(1.0 / m);
  grains.inv_inertia.push_back(1.0 / j);
  grains.blocked.push_back(0);
  grains.area.push_back(u.area);
  grains.first_element.push_back(static_cast<int>(elements.size()));
  grains.element_count.push_back(static_cast<int>(world_circles.size()));
  grains.type.push_back(type_index);
  for (const Circle& c : world_circles) {
    elements.grain.push_back(g);
    elements.ox.push_back(c.x - u.centroid_x);
    elements.oy.push_back(c.y - u.centroid_y);
    elements.radius.push_back(c.r);
    elements.wx.push_back(c.x);
    elements.wy.push_back(c.y);
  }
  return g;
}

void Scene::update_element_positions(std::size_t g) {
  const double c = std::cos(grains.theta[g]), s = std::sin(grains.theta[g]);
  const int e0 = grains.first_element[g], e1 = e0 + grains.element_count[g];
  // Centroid and array pointers in locals: through the vectors the compiler reloaded them for
  // every element (a store to wx may alias them). Same operations, same bits.
  const double x = grains.x[g], y = grains.y[g];
  const double* const ox = elements.ox.data();
  const double* const oy = elements.oy.data();
  double* const wx = elements.wx.data();
  double* const wy = elements.wy.data();
  for (int e = e0; e < e1; ++e) {
    wx[e] = x + c * ox[e] - s * oy[e];
    wy[e] = y + s * ox[e] + c * oy[e];
  }
}

void Scene::update_all_element_positions() {
  for (std::size_t g = 0; g < grains.size(); ++g) update_element_positions(g);
}

void Scene::sync_pair_keys() {
  pair_keys.resize(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const ElementPair& p = pairs[i];
    pair_keys[i] = PairKey{p.a, p.b, p.image_x, p.image_y, p.touching};
  }
  pair_keys_split = first_pair_run_end(pairs);
  touching_pairs.clear();
  for_each_pair_index_in_order(pairs, pair_keys_split, [&](std::size_t k) {
    if (pairs[k].touching) touching_pairs.push_back(static_cast<std::uint32_t>(k));
  });
  pair_keys_source_ = pairs.data();
  pair_keys_version_ = pairs_version_;
}

std::size_t first_pair_run_end(const std::vector<ElementPair>& pairs) {
  std::size_t end = pairs.empty() ? 0 : 1;
  while (end < pairs.size() && pair_order_less(pairs[end - 1], pairs[end])) ++end;
  return end;
}

int PairHistoryLayout::find(const std::string& name) const {
  for (std::size_t i = 0; i < slots.size(); ++i)
    if (slots[i].name == name) return static_cast<int>(i);
  return -1;
}

void flip_pair(ElementPair& p, double* h, const PairHistoryLayout& layout) {
  std::swap(p.a, p.b);
  p.image_x = static_cast<std::int16_t>(-p.image_x);
  p.image_y = static_cast<std::int16_t>(-p.image_y);
  for (std::size_t k = 0; k < layout.slots.size(); ++k)
    if (layout.slots[k].flip == HistoryFlip::negate) h[k] = -h[k];
}

namespace {
// Reorders records and their history rows (stride doubles each) by `order`.
template <class Record>
void permute_with_history(std::vector<Record>& records, std::vector<double>& history, std::size_t stride,
                          const std::vector<std::size_t>& order) {
  std::vector<Record> r;
  std::vector<double> h;
  r.reserve(records.size());
  h.reserve(history.size());
  for (std::size_t i : order) {
    r.push_back(records[i]);
    h.insert(h.end(), history.begin() + static_cast<std::ptrdiff_t>(i * stride),
             history.begin() + static_cast<std::ptrdiff_t>((i + 1) * stride));
  }
  records.swap(r);
  history.swap(h);
}
}  // namespace

void sort_pairs(Scene& s) {
  s.ensure_pair_keys();
  const std::size_t stride = s.history_layout.stride();
  std::vector<std::size_t> order(s.pairs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  // (a, b) is unique in a list: a total order, so the result does not depend on the sort.
  std::sort(order.begin(), order.end(), [&](std::size_t l, std::size_t r) { return pair_order_less(s.pairs[l], s.pairs[r]); });
  permute_with_history(s.pairs, s.pair_history, stride, order);
  order.resize(s.wall_pairs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t l, std::size_t r) { return wall_pair_order_less(s.wall_pairs[l], s.wall_pairs[r]); });
  permute_with_history(s.wall_pairs, s.wall_pair_history, stride, order);
  s.pairs_changed();
}

void Scene::check_pair_history() {
  const std::size_t stride = history_layout.stride();
  if (pair_history.empty() || stride == 0) pair_history.assign(pairs.size() * stride, 0.0);
  if (wall_pair_history.empty() || stride == 0) wall_pair_history.assign(wall_pairs.size() * stride, 0.0);
  if (pair_history.size() != pairs.size() * stride || wall_pair_history.size() != wall_pairs.size() * stride)
    throw std::logic_error("the pairs' history rows are out of step with the pair lists");
}

void Scene::ensure_history_layout() {
  PairHistoryLayout layout;
  for (auto& e : engines) {
    e->set_history_offset(layout.slots.size());
    for (HistorySlot slot : e->history_slots()) {
      slot.name = std::string(e->type()) + "." + slot.name;
      if (layout.find(slot.name) >= 0)
        throw std::invalid_argument("two listed engines keep the contact history '" + slot.name +
                                    "': the same law is listed twice");
      layout.slots.push_back(slot);
    }
  }
  const std::size_t stride = layout.stride();
  history_layout = std::move(layout);
  pair_history.resize(pairs.size() * stride, 0.0);
  wall_pair_history.resize(wall_pairs.size() * stride, 0.0);
}

void Scene::reset_forces() {
  std::fill(grains.fx.begin(), grains.fx.end(), 0.0);
  std::fill(grains.fy.begin(), grains.fy.end(), 0.0);
  std::fill(grains.torque.begin(), grains.torque.end(), 0.0);
  for (Wall& w : walls) w.force = {};
  contact_virial = Mat2::zero();
  axis_stiffness_sum = {0.0, 0.0};
  axis_viscosity_sum = {0.0, 0.0};
  elastic_energy = 0.0;
  max_overlap_ratio = 0.0;
}

double Scene::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t g = 0; g < grains.size(); ++g) {
    // Free DOFs only (a grain blocked in x still moves freely in y).
    const double mx = (grains.blocked[g] & 1) ? 0.0 : grains.mass[g];
    const double my = (grains.blocked[g] & 2) ? 0.0 : grains.mass[g];
    const double j = (grains.blocked[g] & 4) ? 0.0 : grains.inertia[g];
    e += 0.5 * (mx * grains.vx[g] * grains.vx[g] + my * grains.vy[g] * grains.vy[g]) +
         0.5 * j * grains.omega[g] * grains.omega[g];
  }
  return e;
}

}  // namespace clump2d
