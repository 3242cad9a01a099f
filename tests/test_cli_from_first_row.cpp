// The first row of a run started from a saved state (`run --from`, label cli; issue 30): it
// carries the state's stress. Forces are not part of a state, so that row read zero stress, and
// `compare` against YADE (whose first row has the forces of its set-up step) failed a correct pair
// on max_sin_phi: 0.0988, YADE's sin(phi) at eps_a = 0, against 0 (validation/README.md).
//
// On the 40-clump four-stage scene of the YADE route (validation/yade/cases/route_four_stage.toml,
// a row every step):
//  - continued in the shear from its consolidated state: row 0's stress columns (sxx, syy, sxy, p,
//    q, sin_phi) are the prepared run's at the state's step, to within one step of loading (that
//    row holds the forces of the step that led to the state, row 0 those at the state's
//    configuration: 4e-6 of p apart here), and row 1 prints the same forces (one step's);
//  - continued from the end of compaction with start_stage = "equilibrate", which continues bit
//    for bit: every later row equals the prepared run's row of the same step (all columns but
//    the strains and the energy ledger, which count from the new run's start), so the first row is
//    composed without changing a step, and row 0's force columns are exactly those the prepared
//    run printed one step after the state (the forces computed at the state's configuration).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kSource = CLUMP2D_SOURCE_DIR;
const std::string kBinary = std::string(CLUMP2D_BINARY_DIR) + "/bin/clump2d";

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto k = s.find(from);
  EXPECT_NE(k, std::string::npos) << from;
  if (k != std::string::npos) s.replace(k, from.size(), to);
  return s;
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream in(line);
  for (std::string x; std::getline(in, x, ',');) f.push_back(x);
  return f;
}

// The data rows of a series, by their text, with the header's column index.
struct Series {
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<std::string>> rows;
  const std::vector<std::string>* at_step(long long step) const {
    for (const auto& r : rows)
      if (std::stoll(r[col.at("step")]) == step) return &r;
    return nullptr;
  }
  double num(const std::vector<std::string>& r, const char* c) const { return std::stod(r[col.at(c)]); }
};

Series read_series(const fs::path& p) {
  Series s;
  std::stringstream in(slurp(p));
  std::string line;
  std::getline(in, line);
  const auto h = fields(line);
  for (std::size_t i = 0; i < h.size(); ++i) s.col[h[i]] = i;
  while (std::getline(in, line))
    if (!line.empty()) s.rows.push_back(fields(line));
  return s;
}

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST(CliFromFirstRow, CarriesTheStatesStress) {
  const fs::path d = fs::temp_directory_path() / ("clump2d_test_from_first_row_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string four = replaced(slurp(kSource / "validation/yade/cases/route_four_stage.toml"), "output_interval = 200",
                                    "output_interval = 1");
  std::ofstream(d / "four.toml") << four;
  // The shear alone, from the state, for 40 steps.
  std::ofstream(d / "shear.toml") << replaced(replaced(four, "steps = 400000", "steps = 40"), "type = \"biaxial_protocol\"",
                                              "type = \"biaxial_protocol\"\nstart_stage = \"shear\"");
  ASSERT_EQ(sh("'" + kBinary + "' run '" + (d / "four.toml").string() + "' --out '" + (d / "prep").string() + "' --quiet"), 0);
  const fs::path state = d / "prep" / "state_2_consolidate.state";
  ASSERT_TRUE(fs::exists(state));
  // Exit 4: 40 steps end the run before the shear's 0.3 %; the rows are what is read here.
  ASSERT_EQ(sh("'" + kBinary + "' run '" + (d / "shear.toml").string() + "' --from '" + state.string() + "' --out '" +
               (d / "from").string() + "' --quiet"),
            4);
  const Series prep = read_series(d / "prep" / "series.csv"), from = read_series(d / "from" / "series.csv");
  ASSERT_GE(from.rows.size(), 3u);
  const auto& row0 = from.rows[0];
  const long long step0 = std::stoll(row0[from.col.at("step")]);
  const auto* saved = prep.at_step(step0);  // the prepared run's row at the state's step
  ASSERT_NE(saved, nullptr) << "no row at step " << step0;
  EXPECT_EQ(row0[from.col.at("stage")], "shear");
  EXPECT_EQ(from.num(row0, "eps_a"), 0.0);
  const double p = prep.num(*saved, "p");
  ASSERT_GT(p, 0.9e6);  // consolidated at sigma0 = 1 MPa
  for (const char* c : {"sxx", "syy", "sxy", "p", "q"})
    EXPECT_NEAR(from.num(row0, c), prep.num(*saved, c), 1e-4 * p) << c << " (was 0 before issue 30)";
  EXPECT_NEAR(from.num(row0, "sin_phi"), prep.num(*saved, "sin_phi"), 1e-4) << "(was 0 before issue 30)";
  EXPECT_GT(from.num(row0, "sin_phi"), 0.01);
  // The forces of the first step, at the loaded configuration: row 1 prints them too.
  const auto& row1 = from.rows[1];
  EXPECT_EQ(std::stoll(row1[from.col.at("step")]), step0 + 1);
  for (const char* c : {"sxx", "syy", "sxy", "p", "q", "sin_phi", "unbalanced"})
    EXPECT_EQ(row0[from.col.at(c)], row1[from.col.at(c)]) << c;
  EXPECT_GT(from.num(row0, "unbalanced"), 0.0);
  // Bit for bit from the end of compaction (a loaded state: p = 0.1 MPa).
  std::ofstream(d / "equilibrate.toml") << replaced(replaced(four, "steps = 400000", "steps = 60"),
                                                    "type = \"biaxial_protocol\"",
                                                    "type = \"biaxial_protocol\"\nstart_stage = \"equilibrate\"");
  ASSERT_EQ(sh("'" + kBinary + "' run '" + (d / "equilibrate.toml").string() + "' --from '" +
               (d / "prep" / "state_0_compact.state").string() + "' --out '" + (d / "cons").string() + "' --quiet"),
            4);
  const Series cons = read_series(d / "cons" / "series.csv");
  ASSERT_EQ(cons.rows.size(), 61u);
  std::size_t compared = 0;
  for (std::size_t i = 1; i < cons.rows.size(); ++i) {
    const auto* ref = prep.at_step(std::stoll(cons.rows[i][cons.col.at("step")]));
    ASSERT_NE(ref, nullptr);
    for (const auto& [name, c] : cons.col) {
      if (name.rfind("eps_", 0) == 0 || name.find("work") != std::string::npos || name.find("dissipation") != std::string::npos ||
          name == "energy_error")
        continue;
      EXPECT_EQ(cons.rows[i][c], (*ref)[c]) << "row " << i << " column " << name;
      ++compared;
    }
  }
  EXPECT_GT(compared, 60u * 15u);
  const auto* one_after = prep.at_step(std::stoll(cons.rows[0][cons.col.at("step")]) + 1);
  ASSERT_NE(one_after, nullptr);
  for (const char* c : {"sxx", "syy", "sxy", "p", "q", "sin_phi", "unbalanced", "max_overlap_ratio"})
    EXPECT_EQ(cons.rows[0][cons.col.at(c)], (*one_after)[cons.col.at(c)]) << c;
  EXPECT_GT(cons.num(cons.rows[0], "p"), 1e4);
  fs::remove_all(d);
}
