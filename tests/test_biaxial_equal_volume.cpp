// The equal-volume stage 1 (biaxial_protocol compact_volume; label biaxial): the seed paper
// compacts every series of one assembly by the same strain, so all three leave stage 1 at one
// volume. The three series made from one high-angular assembly (the paper's section 4: same
// centroids, orientations and sizes) must end stage 1 at the same cell area to 1e-6, in a
// periodic cell and in a wall box; a target that the angular series cannot reach below
// compact_p_max fails the stage with the volume it reached (exit 4, no overlap-guard stop); and
// the key refuses a second stage-1 criterion and the circular specimen.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/input_error.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"
#include "shapes/assembly.hpp"

namespace {

namespace fs = std::filesystem;
using namespace clump2d;

const fs::path kSource = CLUMP2D_SOURCE_DIR;
const fs::path kRoot = fs::path(CLUMP2D_BINARY_DIR) / "test_biaxial_equal_volume";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

// 40 loose high-angular grains (solid fraction 0.40), coarse clumps to keep the runs short; the
// other series are put in their places by `from` with overlap_rule = "expand".
fs::path high_assembly(const std::string& boundary) {
  const fs::path csv = kRoot / ("high_" + boundary + ".csv");
  if (fs::exists(csv)) return csv;
  fs::create_directories(kRoot);
  const std::string text = "[scene]\nname = \"asm\"\nseed = 1\ndensity = 2000\nsteps = 1\n" +
                           std::string(boundary == "periodic" ? "[cell]\nperiodic = true\n" : "") +
                           "[assembly]\nseries = \"high\"\ncount = 40\n"
                           "gsd = [[10.0, 0.0], [20.0, 40.0], [30.0, 75.0], [40.0, 100.0]]\nsolid_fraction = 0.40\n"
                           "fidelity = 0.05\nmin_radius = 0.1\nmax_circles = 6\nseed = 3\nboundary = \"" +
                           boundary + "\"\n[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\n"
                           "kn = 2.45e9\nks = 2.45e9\nmu = 0.5\n[[engine]]\ntype = \"leapfrog\"\n[[engine]]\ntype = \"critical_timestep\"\n";
  LoadedScene a = read_scene_text(text, "<equal-volume assembly>", kSource);
  write_assembly_csv(*a.assembly, csv);
  return csv;
}

std::string scene(const std::string& series, const fs::path& from, const std::string& boundary, double volume,
                  const std::string& extra = "") {
  std::ostringstream o;
  o.precision(17);
  o << "[scene]\nname = \"ev_" << series << "\"\nseed = 1\ndensity = 2000\nsteps = 2000000\noutput_interval = 5000\n"
    << (boundary == "periodic" ? "[cell]\nperiodic = true\n" : "") << "[assembly]\nseries = \"" << series << "\"\nfrom = \""
    << from.string() << "\"\noverlap_rule = \"expand\"\nfidelity = 0.05\nmin_radius = 0.1\nmax_circles = 6\n"
    << "[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = 2.45e9\nks = 2.45e9\nmu = 0.5\n"
    << "wall_mu = 0.0\n[[engine]]\ntype = \"biaxial_protocol\"\nboundary = \"" << boundary << "\"\ncompact_rate = 5.0\n"
    << "compact_volume = " << volume << "\ncompact_mu = 0.0\nend_stage = \"compact\"\nsigma0 = 1e6\n" << extra
    << "[[engine]]\ntype = \"global_damping\"\nalpha = 5\n[[engine]]\ntype = \"leapfrog\"\n"
    << "[[engine]]\ntype = \"critical_timestep\"\nsafety = 0.5\ninterval = 1000\n";
  return o.str();
}

struct Outcome {
  int exit_code = -1;
  std::string message;
  nlohmann::json summary;
};

Outcome run_text(const std::string& name, const std::string& text, const fs::path& from = {}) {
  const fs::path out = kRoot / name;
  fs::remove_all(out);
  fs::create_directories(kRoot);
  const fs::path file = kRoot / (name + ".toml");
  std::ofstream(file) << text;
  LoadedScene ls = read_scene_file(file);
  RunOptions opt;
  opt.out_dir = out;
  opt.quiet = true;
  if (!from.empty()) opt.from_state = from;
  const RunResult r = run_scene(ls, opt);
  Outcome o{r.exit_code, r.message, {}};
  if (fs::exists(out / "summary.json")) o.summary = nlohmann::json::parse(slurp(out / "summary.json"));
  return o;
}

// The loose assembly's cell (or box) area times this is the target: a solid fraction near 0.8 for
// the coarse clumps, dense but below the jamming of each series.
double loose_area(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t x = line.find("cell_x_m="), y = line.find("cell_y_m=");
    if (x != std::string::npos && y != std::string::npos) return std::stod(line.substr(x + 9)) * std::stod(line.substr(y + 9));
  }
  ADD_FAILURE() << "no cell size in " << csv;
  return 0.0;
}

void expect_three_series_at_one_volume(const std::string& boundary) {
  const fs::path csv = high_assembly(boundary);
  const double volume = 0.52 * loose_area(csv);  // m^2: solid fraction 0.40 / 0.52 = 0.77 of the loose one's solids
  for (const char* series : {"high", "medium", "round"}) {
    SCOPED_TRACE(std::string(boundary) + " " + series);
    const Outcome o = run_text(boundary + "_" + series, scene(series, csv, boundary, volume));
    ASSERT_EQ(o.exit_code, 0) << o.message;
    const nlohmann::json& st = o.summary["stages"][0];
    EXPECT_EQ(st["end_reason"], "volume reached compact_volume");
    EXPECT_TRUE(st["criterion_met"].get<bool>());
    EXPECT_NEAR(st["volume_end_m2"].get<double>() / volume, 1.0, 1e-6);
  }
}

TEST(BiaxialEqualVolume, ThreeSeriesOfOneAssemblyEndStageOneAtOneVolumePeriodic) {
  expect_three_series_at_one_volume("periodic");
}

TEST(BiaxialEqualVolume, ThreeSeriesOfOneAssemblyEndStageOneAtOneVolumeInAWallBox) {
  expect_three_series_at_one_volume("walls");
}

TEST(BiaxialEqualVolume, AVolumeTheAngularSeriesCannotReachFailsAtTheBrakingStress) {
  const fs::path csv = high_assembly("periodic");
  // Solid fraction 0.95 for the high clumps: far beyond their jamming. The stage must stop when the
  // mean stress reaches compact_p_max, say so with the volume it reached, and never crush the
  // packing into the overlap guard (exit 3).
  const Outcome o = run_text("unreachable", scene("high", csv, "periodic", 0.40 / 0.95 * loose_area(csv),
                                                  "compact_p_max = 2e5\n"));
  EXPECT_EQ(o.exit_code, 4) << o.message;
  ASSERT_TRUE(o.summary.is_object()) << o.message;
  EXPECT_FALSE(o.summary["valid"].get<bool>());
  const std::string reasons = o.summary["invalid_reasons"].dump();
  EXPECT_NE(reasons.find("could not reach compact_volume"), std::string::npos) << reasons;
  EXPECT_NE(reasons.find("compact_p_max = 2e+05 Pa"), std::string::npos) << reasons;
  EXPECT_FALSE(o.summary["stages"][0]["criterion_met"].get<bool>());
  EXPECT_GT(o.summary["stages"][0]["volume_end_m2"].get<double>(), 0.40 / 0.95 * loose_area(csv));
}

TEST(BiaxialEqualVolume, AnExpansionFromAStressedStateIsNotBrakedOrFailedByThePressure) {
  // Compress to 0.48 of the loose area (stressed), then from that state expand to 0.52 with a
  // compact_p_max below the state's stress: the stress can only fall, so the stage must land on the
  // volume instead of failing at once as "jammed looser than the target".
  const fs::path csv = high_assembly("periodic");
  const double loose = loose_area(csv);
  const Outcome dense = run_text("dense", scene("high", csv, "periodic", 0.48 * loose));
  ASSERT_EQ(dense.exit_code, 0) << dense.message;
  const double p = dense.summary["stages"][0]["p_end_Pa"].get<double>();
  ASSERT_GT(p, 10.0) << "the dense state should carry a stress";
  std::ostringstream extra;
  extra << "compact_p_max = " << 0.5 * p << "\n";
  std::string text = scene("high", csv, "periodic", 0.52 * loose, extra.str());
  // --from brings the grains; the scene's assembly is replaced by a placeholder grain.
  const std::size_t a = text.find("[assembly]"), b = text.find("[[engine]]");
  text.replace(a, b - a, "[[grain]]\nelements = [[0.05, 0.05, 0.005]]\n");
  text.replace(text.find("periodic = true\n"), 16, "periodic = true\nsize = [1.0, 1.0]\n");
  const Outcome o = run_text("expand", text, kRoot / "dense" / "state_0_compact.state");
  ASSERT_EQ(o.exit_code, 0) << o.message;
  EXPECT_EQ(o.summary["stages"][0]["end_reason"], "volume reached compact_volume");
  EXPECT_NEAR(o.summary["stages"][0]["volume_end_m2"].get<double>() / (0.52 * loose), 1.0, 1e-6);
}

// Setup refuses the scene: exit 2 from the runner, or the InputError itself, naming the key.
void expect_refused(const std::string& name, const std::string& text, const std::string& fragment,
                    const std::string& key = "biaxial_protocol.compact_volume") {
  const fs::path file = kRoot / (name + ".toml");
  fs::create_directories(kRoot);
  std::ofstream(file) << text;
  try {
    LoadedScene ls = read_scene_file(file);
    RunOptions opt;
    opt.out_dir = kRoot / name;
    opt.quiet = true;
    const RunResult r = run_scene(ls, opt);
    EXPECT_EQ(r.exit_code, 2) << r.message;
    EXPECT_NE(r.message.find(fragment), std::string::npos) << r.message;
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(BiaxialEqualVolume, TheKeyRefusesASecondCriterionAndTheCircle) {
  const fs::path csv = high_assembly("periodic");
  expect_refused("two_criteria", scene("high", csv, "periodic", 0.02, "compact_p = 5e4\n"),
                 "compact_volume and compact_p are both set");
  expect_refused("with_solid_fraction", scene("high", csv, "periodic", 0.02, "compact_solid_fraction = 0.8\n"),
                 "compact_volume and compact_solid_fraction are both set");
  // The circular specimen: an open disc of grains, no cell or box to bring to a volume.
  std::string circle = "[scene]\nname = \"ev_circle\"\nseed = 1\ndensity = 2000\nsteps = 100\n[assembly]\n"
                       "series = \"round\"\ncount = 40\nregion = \"circle\"\nfidelity = 0.05\nmin_radius = 0.1\n"
                       "max_circles = 6\nseed = 1\n[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\n"
                       "type = \"linear_spring\"\nkn = 2.45e9\nks = 2.45e9\nmu = 0.5\n[[engine]]\ntype = \"biaxial_protocol\"\n"
                       "boundary = \"circular\"\ncompact_volume = 0.02\n[[engine]]\ntype = \"leapfrog\"\n"
                       "[[engine]]\ntype = \"critical_timestep\"\n";
  expect_refused("circle", circle, "the circular specimen has no cell or box");
  expect_refused("p_max_zero", scene("high", csv, "periodic", 0.02, "compact_p_max = 0.0\n"), "must be positive (Pa)",
                 "biaxial_protocol.compact_p_max");
  std::string without = scene("high", csv, "periodic", 0.02, "compact_p_max = 1e5\ncompact_p = 5e4\n");
  without.replace(without.find("compact_volume = "), std::string("compact_volume = 0.02\n").size(), "");
  expect_refused("p_max_alone", without, "applies to the equal-volume stage 1 only", "biaxial_protocol.compact_p_max");
  // Below the grains' own area (the coarse 40 clumps fill 0.40 of the loose cell).
  expect_refused("below_solids", scene("high", csv, "periodic", 0.30 * loose_area(csv)), "not more than the grains' own area");
}

}  // namespace
