// The bad-input corpus, one file per category (cases/tests/bad/*.toml), run through the real
// `clump2d run` binary (label cli). For every file: exit code 2, one line on stderr naming the file,
// the key and the reason, nothing on stdout, and no result written (the output directory is not even
// created: the scene is read and checked in full before run_scene touches the disk). The table
// also checks that every file of the corpus has a row, so a new bad case cannot go unchecked.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kSource = CLUMP2D_SOURCE_DIR;
const fs::path kBinary = fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d";
const fs::path kBad = kSource / "cases" / "tests" / "bad";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

struct Case {
  const char* file;    // under cases/tests/bad/
  const char* key;     // the key the message must name ("" = none: whole-file errors)
  const char* reason;  // a fragment of the reason
};

// One row per category of the issue. Keys are spelt as the reader reports them.
const std::vector<Case> kCases = {
    {"syntax_error.toml", "", "TOML syntax error at line 6"},
    {"unknown_section.toml", "grains", "unknown section"},
    {"unknown_engine.toml", "engine[1].type", "unknown engine 'gravityy'"},
    {"unknown_scene_key.toml", "scene.stepz", "unknown key; valid keys:"},
    {"unknown_key.toml", "engine[1].linear_spring.kn_", "unknown key; valid keys: kn, ks, mu"},
    {"unknown_assembly_key.toml", "assembly.cont", "unknown key; valid keys:"},
    {"wrong_type.toml", "engine[1].linear_spring.kn", "expected a number"},
    {"wrong_type_scene.toml", "scene.steps", "expected an integer"},
    {"negative_kn.toml", "engine[1].linear_spring.kn", "out of bounds: must be > 0"},
    {"zero_kn.toml", "engine[1].linear_spring.kn", "out of bounds: must be > 0"},
    {"zero_radius.toml", "grain[0].elements[1]", "radius must be positive"},
    {"negative_radius.toml", "grain[0].elements[0]", "radius must be positive"},
    {"negative_density.toml", "scene.density", "out of bounds: must be > 0"},
    {"zero_grain_density.toml", "grain[0].density", "out of bounds"},
    {"nan_value.toml", "engine[1].linear_spring.kn", "not finite"},
    {"nan_element.toml", "grain[0].elements[0]", "not finite"},
    {"nan_dt.toml", "scene.dt", "not finite"},
    {"missing_shape_file.toml", "assembly.shapes", "does not exist"},
    {"missing_assembly_file.toml", "assembly.file", "not found"},
    {"overlapping_grains.toml", "grain", "grains 0 and 1 overlap"},
    {"empty_assembly.toml", "assembly.count", "0 is outside [1, "},
    {"empty_assembly_file.toml", "grain", "the scene has no grains"},
    {"no_grains.toml", "grain", "the scene has no grains"},
    {"missing_integrator.toml", "engine", "exactly one integrator"},
    {"dt_and_critical_timestep.toml", "scene.dt", "both scene.dt and a critical_timestep engine"},
    {"no_timestep.toml", "scene.dt", "no timestep"},
};

TEST(CliBadInput, EveryCorpusFileHasARow) {
  std::set<std::string> rows;
  for (const Case& c : kCases) rows.insert(c.file);
  for (const auto& e : fs::directory_iterator(kBad)) {
    if (e.path().extension() == ".toml") {
      EXPECT_TRUE(rows.count(e.path().filename().string())) << e.path() << " has no row in kCases";
    }
  }
  for (const Case& c : kCases) EXPECT_TRUE(fs::exists(kBad / c.file)) << c.file;
}

TEST(CliBadInput, EachFileFailsWithFileKeyReasonAndWritesNothing) {
  ASSERT_TRUE(fs::exists(kBinary)) << "build the clump2d target first: " << kBinary;
  const fs::path work = fs::temp_directory_path() / ("clump2d_bad_input_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  for (const Case& c : kCases) {
    const fs::path scene = kBad / c.file;
    const fs::path out = work / (std::string(c.file) + ".out");
    const fs::path so = work / (std::string(c.file) + ".stdout"), se = work / (std::string(c.file) + ".stderr");
    const std::string cmd = "'" + kBinary.string() + "' run '" + scene.string() + "' --out '" + out.string() +
                            "' --quiet >'" + so.string() + "' 2>'" + se.string() + "'";
    const int status = std::system(cmd.c_str());
    const std::string err = slurp(se), stdout_text = slurp(so);
    ASSERT_TRUE(WIFEXITED(status)) << c.file;
    EXPECT_EQ(WEXITSTATUS(status), 2) << c.file << ": " << err;
    EXPECT_NE(err.find(scene.string()), std::string::npos) << c.file << ": the file is not named in\n" << err;
    if (*c.key) {
      EXPECT_NE(err.find("key '" + std::string(c.key) + "'"), std::string::npos) << c.file << ":\n" << err;
    }
    EXPECT_NE(err.find(c.reason), std::string::npos) << c.file << ": reason '" << c.reason << "' not in\n" << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << c.file << ": one line expected:\n" << err;
    EXPECT_TRUE(stdout_text.empty()) << c.file << ": " << stdout_text;
    EXPECT_FALSE(fs::exists(out)) << c.file << ": bad input must not create the output directory";
    std::printf("%-32s %s", c.file, err.c_str());
  }
  fs::remove_all(work);
}

}  // namespace
