// The protocol's checkpoint: a run saved in the middle of consolidation (servo integrals, stage
// counters, stage records live in the engine) and resumed in a fresh scene continues bit for bit
// like the uninterrupted run. Exact equality: the resumed run performs the same operations.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/state_io.hpp"
#include "protocols/biaxial_protocol.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"
#include "state_patch_util.hpp"

using namespace clump2d;
namespace fs = std::filesystem;

TEST(BiaxialCheckpoint, ResumeMidConsolidationIsExact) {
  const fs::path file = fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "biaxial" / "small_mu05.toml";
  LoadedScene a = read_scene_file(file);
  setup_engines(a.scene);
  // Into consolidation (compaction ends near step 25 000, equilibration ~5 000 steps later).
  while (current_stage(a.scene).index < BiaxialProtocol::Consolidate && a.scene.step < 100000) advance(a.scene, 100);
  ASSERT_EQ(current_stage(a.scene).name, "consolidate");
  advance(a.scene, 2000);
  const fs::path state = fs::path(CLUMP2D_BINARY_DIR) / "test_biaxial_checkpoint.state";
  save_state_file(a.scene, state);

  LoadedScene b = read_scene_file(file);
  setup_engines(b.scene);
  load_state_file(b.scene, state, true);
  b.scene.pairs_valid = true;  // as run_scene does on --resume: keep the saved contact list
  EXPECT_EQ(current_stage(b.scene).name, "consolidate");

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
  EXPECT_EQ(current_stage(a.scene).name, current_stage(b.scene).name);
  fs::remove(state);
}

namespace {

const BiaxialProtocol& protocol_of(const Scene& s) {
  for (const auto& e : s.engines)
    if (const auto* p = dynamic_cast<const BiaxialProtocol*>(e.get())) return *p;
  throw std::runtime_error("no biaxial_protocol");
}

void expect_same_motion(const Scene& a, const Scene& b) {
  ASSERT_EQ(a.step, b.step);
  EXPECT_EQ(a.cell.h.xx, b.cell.h.xx);
  EXPECT_EQ(a.cell.h.yy, b.cell.h.yy);
  for (std::size_t g = 0; g < a.grains.size(); ++g) {
    ASSERT_EQ(a.grains.x[g], b.grains.x[g]) << g;
    ASSERT_EQ(a.grains.omega[g], b.grains.omega[g]) << g;
  }
}

}  // namespace

// A checkpoint written at the step a stage ends: the next step belongs to the next stage and runs
// at its friction (here compaction at mu = 0, equilibration at the law's 0.5: a stage change with
// the contacts of a compacted packing). The resumed run must use it from its first step, whether the engines are set up
// after the load (the runner's order) or before it (the friction is the law's saved state).
TEST(BiaxialCheckpoint, ResumeAtTheStepAStageEndsKeepsTheNextStagesFriction) {
  const fs::path file = fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "biaxial" / "small_mu05.toml";
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  std::string scene = text.str();
  const std::string line = "equilibrate_mu = 0.0";
  const std::size_t at = scene.find(line);
  ASSERT_NE(at, std::string::npos);
  scene.erase(at, scene.find('\n', at) - at);  // equilibrate with the law's mu = 0.5

  LoadedScene a = read_scene_text(scene, "<stage-change>", file.parent_path());
  setup_engines(a.scene);
  while (protocol_of(a.scene).stage_end_tag() != "0_compact" && a.scene.step < 200000) advance(a.scene, 1);
  ASSERT_EQ(protocol_of(a.scene).stage_end_tag(), "0_compact");
  ASSERT_EQ(dynamic_cast<const ContactModel&>(*a.scene.engines[1]).slip_limit(a.scene, 1.0, false), 0.5) << "the next step's friction";
  const fs::path state = fs::path(CLUMP2D_BINARY_DIR) / "test_biaxial_checkpoint_stage_end.state";
  save_state_file(a.scene, state);

  LoadedScene b = read_scene_text(scene, "<stage-change>", file.parent_path());  // the runner's order
  load_state_file(b.scene, state, StateUse::resume);
  setup_engines(b.scene, false);
  LoadedScene c = read_scene_text(scene, "<stage-change>", file.parent_path());  // set up, then loaded
  setup_engines(c.scene);
  load_state_file(c.scene, state, StateUse::resume);
  for (Scene* s : {&b.scene, &c.scene}) {
    s->pairs_valid = true;
    EXPECT_EQ(dynamic_cast<const ContactModel&>(*s->engines[1]).slip_limit(*s, 1.0, false), 0.5);
  }

  advance(a.scene, 2000);
  advance(b.scene, 2000);
  advance(c.scene, 2000);
  expect_same_motion(a.scene, b.scene);
  expect_same_motion(a.scene, c.scene);
  EXPECT_EQ(current_stage(b.scene).name, "equilibrate");
  fs::remove(state);
}

namespace {

// The protocol's section of a state, with the i64 or f64 at `offset` replaced, loaded back into a
// protocol of the same scene: returns the load's error message ("" if it loaded).
template <class T>
std::string load_patched_protocol(std::size_t offset, T value) {
  const fs::path file = fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "biaxial" / "small_mu05.toml";
  LoadedScene a = read_scene_file(file);
  setup_engines(a.scene);
  advance(a.scene, 10);
  BiaxialProtocol& p = const_cast<BiaxialProtocol&>(protocol_of(a.scene));
  return test::load_patched([&](StateWriter& w) { p.save_state(w); }, offset, value, [&](StateReader& r) { p.load_state(r); });
}

}  // namespace

// A state whose checksum is right can still carry a saved NaN or a hand-edited field. The stage
// indexes the stage records, the servo fields feed the step, and the lateral error sums decide
// validity: a NaN there made lateral_stress_reason's test pass and the run read as valid.
TEST(BiaxialCheckpoint, ProtocolStateFieldsAreChecked) {
  // Layout (BiaxialProtocol::save_state): stage, pending stage (i64), pending reason (u64 length
  // and its bytes: empty 10 steps in), strain reference (2 f64), stage steps, hold (i64), the two
  // servos (2 f64 each), then stiffness x/y, rate x/y, err_max, err_max_settled, err_sum, ...
  constexpr std::size_t kStage = 0, kServoXSum = 8 + 8 + 8 + 16 + 8 + 8, kServoYSum = kServoXSum + 16;
  constexpr std::size_t kErrSum = kServoXSum + 32 + 6 * 8;
  EXPECT_EQ(load_patched_protocol<std::int64_t>(kStage, 0), "") << "the unpatched section (stage 0) must load";
  EXPECT_NE(load_patched_protocol<std::int64_t>(kStage, 7).find("biaxial_protocol.stage = 7 is outside [-1, 3]"),
            std::string::npos);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_NE(load_patched_protocol(kErrSum, nan).find("biaxial_protocol.lateral_error_sum is not finite"), std::string::npos);
  EXPECT_NE(load_patched_protocol(kServoXSum, inf).find("biaxial_protocol.servo_x.sum is not finite"), std::string::npos);
  EXPECT_NE(load_patched_protocol(kServoYSum, nan).find("biaxial_protocol.servo_y.sum is not finite"), std::string::npos);
}
