// The runner's numerical guards act on every step, whatever the output interval, and say what went
// wrong (label stability), through the real `clump2d run`:
//   - a blow-up between two output rows stops the run (exit 3): the unstable disc row of
//     test_stability_blowup.cpp with one row per 10^6 steps (the guard used to look at rows only,
//     so the same scene exited 0 at output_interval 100 and 3 at 1);
//   - a 1e4 m/s impact is tunnelling (an element stepping more than half the smallest radius per
//     step), not a result (it used to exit 0 with the discs passed through each other);
//   - an overlap beyond a radius between two grains whose motion is prescribed is a physical crush
//     (no timestep fixes it); between free grains it is soft contacts or a too large timestep;
//   - in every case: exit 3, one line on stderr, failure.json with the reason, no summary.json and
//     no series.csv.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

const fs::path kBinary = fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d";
const fs::path kRoot = fs::path(CLUMP2D_BINARY_DIR) / "test_stability_guards";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

struct Out {
  int code = -1;
  std::string err;
  fs::path dir;
};

Out run(const std::string& name, const std::string& scene_text) {
  fs::create_directories(kRoot);
  const fs::path scene = kRoot / (name + ".toml"), out = kRoot / name, err = kRoot / (name + ".stderr");
  fs::remove_all(out);
  std::ofstream(scene) << scene_text;
  const std::string cmd = "'" + kBinary.string() + "' run '" + scene.string() + "' --out '" + out.string() + "' --quiet >/dev/null 2>'" +
                          err.string() + "'";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(err), out};
}

void expect_failure(const Out& r, const std::string& fragment) {
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("numerical blow-up at step"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(r.dir / "summary.json"));
  EXPECT_FALSE(fs::exists(r.dir / "series.csv"));
  ASSERT_TRUE(fs::exists(r.dir / "failure.json"));
  const auto j = nlohmann::json::parse(slurp(r.dir / "failure.json"));
  EXPECT_FALSE(j["valid"].get<bool>());
  EXPECT_NE(j["reason"].get<std::string>().find(fragment), std::string::npos);
  EXPECT_TRUE(fs::exists(r.dir / "series.failed.csv"));
}

// The engines, in order: collider, law, `forces` (e.g. gravity), integrator, `timestep`.
std::string engines(double kn, const std::string& timestep, const std::string& forces = "") {
  std::ostringstream o;
  o << "[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = " << kn << "\nks = " << kn
    << "\nmu = 0.3\n" << forces << "[[engine]]\ntype = \"leapfrog\"\n" << timestep;
  return o.str();
}

// Ten discs in a row, pre-compressed, at 1.5 x the true critical timestep (the row of
// test_stability_blowup.cpp), with a single output row at the end.
TEST(StabilityGuards, ABlowUpBetweenRowsStopsTheRun) {
  std::ostringstream o;
  o.precision(17);
  const int n = 10;
  const double r = 0.01, overlap = 1e-3 * r, pitch = 2.0 * r - overlap, right = 2.0 * r * n - overlap * (n + 1);
  o << "[scene]\nname = \"row\"\ndensity = 1000.0\nsteps = 20000\noutput_interval = 1000000\n"
       "allow_initial_overlap = true\nallow_unstable_dt = true\nsnapshots = false\n\n";
  o << "[[wall]]\nname = \"left\"\npoint = [0.0, 0.0]\nnormal = [1.0, 0.0]\n";
  o << "[[wall]]\nname = \"right\"\npoint = [" << right << ", 0.0]\nnormal = [-1.0, 0.0]\n\n";
  for (int i = 0; i < n; ++i) {
    o << "[[grain]]\nelements = [[" << r - overlap + i * pitch << ", 0.0, " << r << "]]\n";
    if (i == n / 2) o << "velocity = [0.002, 0.0]\n";
  }
  // 1.5 x the true critical timestep: the Gershgorin bound of this row is 0.989 of the true
  // value (test_stability_blowup.cpp), so safety 1.5 / 0.989.
  o << "\n[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = 1e6\nks = 1e5\nmu = 0.0\n"
       "[[engine]]\ntype = \"leapfrog\"\n[[engine]]\ntype = \"critical_timestep\"\nsafety = "
    << 1.5 / std::sqrt((2.0 * (1.0 + std::cos(M_PI / (n + 1)))) / 4.0) << "\ninterval = 1\n";
  expect_failure(run("row", o.str()), "the timestep is too large");
}

TEST(StabilityGuards, A1e4MetrePerSecondImpactIsTunnelling) {
  const std::string t = std::string("[scene]\nname = \"impact\"\ndensity = 1000.0\nsteps = 1000\noutput_interval = 100\n\n") +
                        "[[grain]]\nelements = [[0.0, 0.0, 0.01]]\nvelocity = [1e4, 0.0]\n"
                        "[[grain]]\nelements = [[0.05, 0.0, 0.01]]\n" +
                        engines(1e7, "[[engine]]\ntype = \"critical_timestep\"\nsafety = 0.5\n");
  expect_failure(run("impact", t), "tunnelling");
}

TEST(StabilityGuards, PrescribedGrainsDrivenIntoEachOtherAreACrush) {
  // Two discs whose motion is prescribed (every DOF blocked, velocities towards each other), and a
  // free one far away that sets the timestep.
  const std::string t = std::string("[scene]\nname = \"crush\"\ndensity = 1000.0\nsteps = 200000\noutput_interval = 100000\n\n") +
                        "[[grain]]\nelements = [[0.0, 0.0, 0.01]]\nblocked = \"xyr\"\nvelocity = [0.5, 0.0]\n"
                        "[[grain]]\nelements = [[0.021, 0.0, 0.01]]\nblocked = \"xyr\"\nvelocity = [-0.5, 0.0]\n"
                        "[[grain]]\nelements = [[0.5, 0.5, 0.01]]\n" +
                        engines(1e6, "[[engine]]\ntype = \"critical_timestep\"\nsafety = 0.5\n");
  expect_failure(run("crush", t), "physical crush: grains 0 and 1");
}

TEST(StabilityGuards, AnOverlapBeyondARadiusWithAFreeGrainIsTheContactsOrTheTimestep) {
  // A free disc resting under gravity on a fixed one, on contacts so soft that the static overlap
  // m g / kn = 0.31 N/m / 10 N/m^2 = 3 cm is three radii: it sinks slowly (no tunnelling) past a
  // radius. One of the two moves freely: not a crush.
  // dt = 1 ms, a hundredth of the contact period (2 pi sqrt(m / kn) = 1.1 s): nothing tunnels.
  const std::string t = std::string("[scene]\nname = \"soft\"\ndensity = 1000.0\ndt = 1e-3\nsteps = 200000\noutput_interval = 100000\n\n") +
                        "[[grain]]\nelements = [[0.0, 0.0, 0.01]]\nblocked = \"xyr\"\n"
                        "[[grain]]\nelements = [[0.0, 0.02, 0.01]]\nblocked = \"xr\"\n" +
                        engines(10.0, "", "[[engine]]\ntype = \"gravity\"\nacceleration = [0.0, -9.81]\n");
  const Out r = run("soft", t);
  expect_failure(r, "the contacts are too soft for the load or the timestep too large");
  EXPECT_EQ(r.err.find("physical crush"), std::string::npos) << r.err;
  // The fixed disc (grain 0) moves as prescribed: the message names the other possible cause.
  expect_failure(r, "since grain 0 moves as prescribed");
}

}  // namespace
