// The contact network of the scene now, for outputs (the VTK contacts dataset, the Python
// module's Simulation.contacts()): every touching element pair in (a, b) order, then every
// touching element-wall contact in (wall, element) order, with its geometry from the current
// positions and its forces from the last law evaluation (ElementPair, WallPair). Per unit
// thickness, SI. O(pairs); never called per step.
#pragma once

#include <cstdint>
#include <vector>

#include "core/scene.hpp"

namespace clump2d {

struct ContactNetwork {
  // A pair: from = a's centre, to = the centre of b's periodic image (x_b + H image).
  // A wall contact: from = the foot of the element's centre on the wall line, to = the centre.
  std::vector<Vec2> from, to;
  std::vector<Vec2> normal;              // unit: a -> b, or the wall's normal (into the grains)
  std::vector<double> fn, fs;            // N/m: normal (> 0 compression) and along perp(n) = (-n_y, n_x), on b
  std::vector<double> overlap;           // m: r_a + r_b - |to - from|, or r - gap
  std::vector<double> friction_limit;    // N/m: |fs| at which the contact slides now (NaN: no contact law)
  std::vector<std::uint8_t> sliding;     // 1 at the Coulomb limit
  std::vector<std::int32_t> element_a, element_b;  // element_b = -1 for a wall contact
  std::vector<std::int32_t> grain_a, grain_b;      // grain_b = -1 for a wall contact
  std::vector<std::int32_t> wall;                  // the wall's index, -1 for an element pair
  std::size_t size() const { return fn.size(); }
};

ContactNetwork contact_network(const Scene& s);

}  // namespace clump2d
