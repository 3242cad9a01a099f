// verlet_collider: finds element pairs of different grains (and element-wall pairs) within
// interaction range plus a Verlet skin, with a cell list in the periodic cell's reduced coordinates
// (O(N) per rebuild), and rebuilds only when some element may have crossed half the skin.
// YADE: InsertionSortCollider(verletDist); LIGGGHTS: neighbor ... bin + neigh_modify delay 0.
#pragma once

#include <vector>

#include "core/engine.hpp"
#include "core/math2.hpp"
#include "core/scene.hpp"

namespace clump2d {

class VerletCollider final : public Engine {
 public:
  explicit VerletCollider(ParamValues p);
  static std::vector<ParamSpec> param_specs();
  const char* type() const override { return "verlet_collider"; }
  void setup(Scene& scene) override;
  void step(Scene& scene) override;
  // The Verlet references of the last rebuild: a resumed run (or one --from a state this collider
  // wrote) must rebuild when the uninterrupted one would, since a rebuild wraps the grains.
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;
  bool continues_from_state() const override { return true; }

  // Forces a rebuild now (the scene changed outside the normal motion). Public for tests.
  void rebuild(Scene& scene);

 private:
  bool needs_rebuild(const Scene& scene) const;
  void compute_grain_reach(const Scene& scene);
  void wrap_grains(Scene& scene);
  // The steps of rebuild(), in order. The cell list: nx x ny cells tiling the unit square of
  // reduced coordinates (periodic) or the elements' bounding box (open), positions to reduced
  // coordinates by to_reduced (x - origin).
  struct CellGrid {
    int nx = 1, ny = 1;
    Mat2 to_reduced = Mat2::identity();
    Vec2 origin{0.0, 0.0};
    bool periodic = false;
  };
  CellGrid plan_grid(const Scene& scene) const;
  void bin_elements(const Scene& scene, const CellGrid& grid);  // counting sort by cell (sorted_*)
  void find_pairs(const Scene& scene, const CellGrid& grid);    // new_pairs_, in (a, b) order
  void carry_pair_history(Scene& scene);                        // new_pairs_ -> scene.pairs, histories kept
  void find_wall_pairs(Scene& scene);
  void take_reference(const Scene& scene);                      // the Verlet test's reference state

  double skin_ = 0.0;      // m
  double max_radius_ = 0.0;
  long long rebuilds_ = 0;
  bool restored_ = false;  // load_state gave the references: setup keeps the scene's list

  // Reference state at the last rebuild, per grain (the Verlet test bounds element motion by its
  // grain's; see needs_rebuild).
  std::vector<double> ref_gx_, ref_gy_;  // centroids after the wrap, m
  std::vector<double> ref_theta_;        // rad
  std::vector<double> grain_reach_;      // largest |body offset| of the grain's elements, m
  std::vector<Vec2> ref_wall_points_;
  Mat2 ref_h_inverse_ = Mat2::identity();

  // Scratch kept between rebuilds so a rebuild allocates nothing in steady state.
  // The elements sorted by cell (counting sort): cell c holds sorted positions
  // [cell_begin_[c], cell_begin_[c + 1]); per sorted position the element index, its position
  // wrapped into the periodic cell (m), the cell vectors it was wrapped by (x = wrapped + H shift),
  // its radius and grain, contiguous so the neighbour search streams them.
  std::vector<int> cell_begin_, cell_fill_, cell_of_, element_shift_x_, element_shift_y_, sorted_element_;
  std::vector<double> sorted_x_, sorted_y_, sorted_r_;
  std::vector<int> sorted_grain_, sorted_shift_x_, sorted_shift_y_;
  std::vector<ElementPair> new_pairs_;
  std::vector<double> new_history_;  // new_pairs_' history rows (stride of the scene's layout)
  std::vector<WallPair> new_wall_pairs_;
  std::vector<double> new_wall_history_;
};

}  // namespace clump2d
