#include "protocols/periodic_cell_boundary.hpp"

#include <cmath>

#include "core/input_error.hpp"

namespace clump2d {

void PeriodicCellBoundary::setup(Scene& scene, bool /*fresh*/, bool /*after_compaction*/) {
  if (!scene.cell.periodic)
    throw InputError(scene.scene_file, "cell",
                     "biaxial_protocol boundary = \"periodic\" needs a periodic cell: add [cell] periodic = true (the "
                     "cell is then the assembly's), or choose boundary = \"walls\" or \"circular\"");
  box_ = find_wall_box(scene);
}

double PeriodicCellBoundary::area(const Scene& scene) const { return std::fabs(scene.cell.h.det()); }

Stress2 PeriodicCellBoundary::controlled_stress(const Scene& scene, double area, Vec2 /*rates*/) const {
  return love_stress(scene, area, kinetic_);
}

void PeriodicCellBoundary::apply(Scene& scene, Vec2 rates) {
  // Compression positive rates shrink the cell: L = diag(-rate_x, -rate_y), no rotation/shear.
  scene.cell.velocity_gradient = {-rates.x, 0.0, 0.0, -rates.y};
}

}  // namespace clump2d
