// A periodic cell compressed below what the collider can grid (each width under 3 cells of
// 2 r_max + skin): the packing was crushed, which is a numerical failure of the run (exit 3,
// failure.json), not a bug (exit 1). The collider throws it; the runner and the Python module
// turn it into their numerical-failure path.
#pragma once

#include <stdexcept>

namespace clump2d {

class CellCollapseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace clump2d
