// The protocol's checkpoint: a run saved in the middle of consolidation (servo integrals, stage
// counters, stage records live in the engine) and resumed in a fresh scene continues bit for bit
// like the uninterrupted run. Exact equality: the resumed run performs the same operations.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/state_io.hpp"
#include "protocols/biaxial_protocol.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

using namespace clump2d;
namespace fs = std::filesystem;

TEST(BiaxialCheckpoint, ResumeMidConsolidationIsExact) {
  const fs::path file = fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "biaxial" / "small_mu05.toml";
  LoadedScene a = read_scene_file(file);
  setup_engines(a.scene);
  // Into consolidation (compaction ends near step 25 000, equilibration ~5 000 steps later).
  while (a.scene.stage_index < BiaxialProtocol::Consolidate && a.scene.step < 100000) advance(a.scene, 100);
  ASSERT_EQ(a.scene.stage, "consolidate");
  advance(a.scene, 2000);
  const fs::path state = fs::path(CLUMP2D_BINARY_DIR) / "test_biaxial_checkpoint.state";
  save_state_file(a.scene, state);

  LoadedScene b = read_scene_file(file);
  setup_engines(b.scene);
  load_state_file(b.scene, state, true);
  b.scene.pairs_valid = true;  // as run_scene does on --resume: keep the saved contact list
  EXPECT_EQ(b.scene.stage, "consolidate");

  advance(a.scene, 3000);
  advance(b.scene, 3000);
  EXPECT_EQ(a.scene.step, b.scene.step);
  EXPECT_EQ(a.scene.cell.h.xx, b.scene.cell.h.xx);
  EXPECT_EQ(a.scene.cell.h.yy, b.scene.cell.h.yy);
  EXPECT_EQ(a.scene.cell.velocity_gradient.xx, b.scene.cell.velocity_gradient.xx);
  EXPECT_EQ(a.scene.cell.velocity_gradient.yy, b.scene.cell.velocity_gradient.yy);
  for (std::size_t g = 0; g < a.scene.grains.size(); ++g) {
    ASSERT_EQ(a.scene.grains.x[g], b.scene.grains.x[g]) << g;
    ASSERT_EQ(a.scene.grains.vy[g], b.scene.grains.vy[g]) << g;
  }
  EXPECT_EQ(a.scene.stage, b.scene.stage);
  fs::remove(state);
}
