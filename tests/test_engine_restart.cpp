// A checkpoint is a restart point, not an approximation: running 2N steps straight and running N,
// saving the state, loading it into a freshly read scene (as `clump2d run --resume` does) and
// running N more must give the bit-identical mechanical state and the same energy ledger.
// Uses cases/tests/clumps_box.toml (frictional clumps in a box: contact histories matter).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "core/state_io.hpp"
#include "engine_test_util.hpp"

namespace clump2d {
namespace {

TEST(EngineRestart, CheckpointAndResumeIsBitIdentical) {
  const std::filesystem::path scene = std::filesystem::path(CLUMP2D_SOURCE_DIR) / "cases" / "tests" / "clumps_box.toml";
  const long long half = 15000;
  LoadedScene straight = read_scene_file(scene);
  setup_engines(straight.scene);
  advance(straight.scene, 2 * half);

  LoadedScene first = read_scene_file(scene);
  setup_engines(first.scene);
  advance(first.scene, half);
  const std::filesystem::path state =
      std::filesystem::temp_directory_path() / ("clump2d_restart_" + std::to_string(::getpid()) + ".state");
  save_state_file(first.scene, state);

  LoadedScene resumed = read_scene_file(scene);
  setup_engines(resumed.scene);  // run_scene's order for --resume: set up, then load the checkpoint
  load_state_file(resumed.scene, state, true);
  resumed.scene.pairs_valid = true;
  advance(resumed.scene, half);
  std::filesystem::remove(state);

  EXPECT_EQ(resumed.scene.step, straight.scene.step);
  EXPECT_EQ(test::state_hash(resumed.scene), test::state_hash(straight.scene));
  EXPECT_EQ(resumed.scene.energy.friction_dissipation, straight.scene.energy.friction_dissipation);
  EXPECT_EQ(resumed.scene.energy.initial, straight.scene.energy.initial);
  EXPECT_EQ(resumed.scene.elastic_energy, straight.scene.elastic_energy);
  EXPECT_EQ(resumed.scene.kinetic_centred, straight.scene.kinetic_centred);
}

}  // namespace
}  // namespace clump2d
