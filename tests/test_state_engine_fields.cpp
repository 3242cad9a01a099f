// A state whose checksum is right can still hold a NaN that was saved or a hand-edited field
// (docs/exit-codes.md, "State files"). The engines' own sections are checked at load: here each
// section is saved, one field is patched at its offset in the section's layout, and the load must
// refuse it with the field's name. The biaxial protocol, the circular servo and the collider have
// their cases beside their other tests (test_biaxial_checkpoint, test_biaxial_circular_servo,
// test_engine_collider).
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <string>

#include "engine_test_util.hpp"
#include "protocols/circular_specimen.hpp"
#include "run/vtk_frames.hpp"
#include "state_patch_util.hpp"

namespace clump2d {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Two discs in contact in a periodic cell, with the given engines after the collider and the law.
LoadedScene two_disc_cell(const std::string& engines) {
  return test::load(
      "[scene]\ndt = 1e-7\nsteps = 1\nallow_initial_overlap = true\n[cell]\nperiodic = true\nsize = [0.1, 0.1]\n"
      "[[grain]]\nelements = [[0.03, 0.05, 0.01]]\n[[grain]]\nelements = [[0.0499, 0.05, 0.01]]\n"
      "[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = 1e7\nks = 1e7\nmu = 0.5\n" +
      engines);
}

Engine& engine_of(Scene& s, const std::string& type) {
  for (auto& e : s.engines)
    if (e->type() == type) return *e;
  throw std::runtime_error("no engine " + type);
}

// Leapfrog keeps the boundary work of the previous half step: a NaN would poison the energy ledger.
TEST(StateEngineFields, LeapfrogPendingWork) {
  LoadedScene l = two_disc_cell("[[engine]]\ntype = \"leapfrog\"\n");
  setup_engines(l.scene);
  advance(l.scene, 3);
  Engine& e = engine_of(l.scene, "leapfrog");
  auto save = [&](StateWriter& w) { e.save_state(w); };
  auto load = [&](StateReader& r) { e.load_state(r); };
  EXPECT_EQ(test::load_patched(save, 8, 0.0, load), "");  // layout: has_prev (u64), pending (f64), prev
  EXPECT_NE(test::load_patched(save, 8, kNaN, load).find("leapfrog.pending is not finite"), std::string::npos);
}

// The simple shear protocol's counters set its recording cadence; its strain ends the run.
TEST(StateEngineFields, SimpleShearCountersAndStrain) {
  LoadedScene l = two_disc_cell(
      "[[engine]]\ntype = \"simple_shear_protocol\"\nsigma_n = 1e5\nshear_rate = 1.0\nshear_strain = 0.1\n"
      "[[engine]]\ntype = \"leapfrog\"\n");
  setup_engines(l.scene);
  advance(l.scene, 3);
  Engine& e = engine_of(l.scene, "simple_shear_protocol");
  auto save = [&](StateWriter& w) { e.save_state(w); };
  auto load = [&](StateReader& r) { e.load_state(r); };
  // Layout: gamma, area_0 (f64), flips, steps (i64), the servo, the curves.
  EXPECT_EQ(test::load_patched<std::int64_t>(save, 24, 3, load), "");
  EXPECT_NE(test::load_patched(save, 0, kNaN, load).find("simple_shear_protocol.gamma is not finite"), std::string::npos);
  EXPECT_NE(test::load_patched<std::int64_t>(save, 24, -5, load).find("simple_shear_protocol.steps = -5 is outside"), std::string::npos);
  EXPECT_NE(test::load_patched(save, 32, kNaN, load).find("simple_shear_protocol.servo.sum is not finite"), std::string::npos);
  // The normal-stress error's max, sum (f64) and count (i64) close the section: they decide
  // validity, and a NaN mean would pass the tolerance test.
  StateWriter w;
  save(w);
  const std::size_t end = w.buffer().size();
  EXPECT_NE(test::load_patched(save, end - 16, kNaN, load).find("simple_shear_protocol.normal_stress_error_sum is not finite"),
            std::string::npos);
  EXPECT_NE(test::load_patched<std::int64_t>(save, end - 8, -1, load).find("simple_shear_protocol.normal_stress_error_count"),
            std::string::npos);
}

// The circular specimen's geometry places the driven layer and the measurement circle.
TEST(StateEngineFields, CircularSpecimenGeometry) {
  CircularSpecimen saved;
  saved.radius = 0.65;
  auto save = [&](StateWriter& w) { saved.save(w); };
  CircularSpecimen loaded;
  auto load = [&](StateReader& r) { loaded.load(r); };
  // Layout: layer, margin, centre.x, centre.y, radius, ... (f64), selected, layer grains (i64).
  EXPECT_EQ(test::load_patched(save, 32, 0.65, load), "");
  EXPECT_NE(test::load_patched(save, 32, kNaN, load).find("circular_specimen.radius is not finite"), std::string::npos);
  EXPECT_NE(test::load_patched<std::int64_t>(save, 15 * 8 + 8, -1, load).find("circular_specimen.layer_grains = -1 is outside"),
            std::string::npos);
}

// The displacement frames count whole cell crossings, stored as doubles: casting NaN to int64 is
// undefined behaviour.
TEST(StateEngineFields, DisplacementCellCrossings) {
  LoadedScene l = two_disc_cell("[[engine]]\ntype = \"leapfrog\"\n");
  setup_engines(l.scene);
  GrainDisplacement saved;
  saved.reset(l.scene);
  auto save = [&](StateWriter& w) { saved.save(w); };
  GrainDisplacement loaded;
  auto load = [&](StateReader& r) { loaded.load(r, l.scene); };
  // Layout: the strain reference (2 f64), three position sets (step, then 4 arrays of 2 grains:
  // count + 2 values each), then wraps_x (count, 2 values), wraps_y.
  const std::size_t wraps_x0 = 16 + 3 * (8 + 4 * (8 + 16)) + 8;
  EXPECT_EQ(test::load_patched(save, wraps_x0, 2.0, load), "");
  EXPECT_NE(test::load_patched(save, wraps_x0, kNaN, load).find("grain_displacement.wraps_x[0] is not finite"), std::string::npos);
  EXPECT_NE(test::load_patched(save, wraps_x0, 1e300, load).find("beyond 2^53"), std::string::npos);
  EXPECT_NE(test::load_patched(save, 16 + 8 + 8, kNaN, load).find("grain_displacement.x[0] is not finite"), std::string::npos);
}

}  // namespace
}  // namespace clump2d
