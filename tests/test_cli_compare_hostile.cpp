// The hostile-input corpus, compare and report rows (label cli; issue 30): inputs that made
// `clump2d compare` or `clump2d report` judge what is not a result, or allocate without bound. Each
// row is run through the real binary with the corpus' checks (tests/cli_hostile_util.hpp: exit
// code, the key and a fragment of the message, an exit-2 case within 2 s and no output directory):
//  - --points beyond the tolerance file's bound for compare.points (10^9 allocated until the OOM
//    killer stopped it);
//  - a run directory without summary.json (a run that did not finish);
//  - a series cut mid-row (no end of line at the end of the file), a row with another field count
//    than the header, a value that is not a number;
//  - "valid": "false" (a string) in summary.json, read as valid by compare and by the report;
//    a summary without "valid" in a campaign's results.
#include "cli_hostile_util.hpp"

#include <functional>

namespace {

using namespace hostile;

const char* kHeader = "step,stage,eps_a,eps_v,sin_phi\n";

// A run directory: the header, shear rows at eps_a 0 .. 0.04, a summary (unless `summary` is "").
fs::path run_dir(const fs::path& d, const std::string& name, const std::string& tail = "",
                 const std::string& summary = "{\"valid\": true}\n") {
  std::string series = kHeader;
  for (int i = 0; i <= 4; ++i)
    series += std::to_string(i) + ",shear," + std::to_string(0.01 * i) + ",0," + std::to_string(0.1 + 0.05 * i) + "\n";
  write_file(d / name / "series.csv", series + tail);
  if (!summary.empty()) write_file(d / name / "summary.json", summary);
  return d / name;
}

std::string compare_args(const fs::path& a, const fs::path& b, const fs::path& d, const std::string& extra = "") {
  return "compare " + quoted(a) + " " + quoted(b) + " --no-plot --out " + quoted(d / "out") + extra;
}

struct Row {
  std::string name, how;
  std::function<std::string(const fs::path&)> make;  // the arguments, after writing the inputs into the dir
  Expect expect;
};

std::vector<Row> rows() {
  std::vector<Row> c;
  // --- the grid size
  c.push_back({"compare_points_1e9", "compare --points 1000000000 (allocated until the OOM killer stopped it)",
               [](const fs::path& d) { return compare_args(run_dir(d, "a"), run_dir(d, "b"), d, " --points 1000000000"); },
               {2, "--points", "must be an integer in [3, 1000000]"}});
  c.push_back({"compare_points_above_bound", "compare --points 1000001: one above the bound",
               [](const fs::path& d) { return compare_args(run_dir(d, "a"), run_dir(d, "b"), d, " --points 1000001"); },
               {2, "--points", "integer in [3, 1000000]"}});
  c.push_back({"compare_points_1", "compare --points 1 (a grid of one point divides by zero)",
               [](const fs::path& d) { return compare_args(run_dir(d, "a"), run_dir(d, "b"), d, " --points 1"); },
               {2, "--points", "integer in [3, 1000000]"}});
  c.push_back({"compare_points_3", "compare --points 3: the least allowed grid (the positive control)",
               [](const fs::path& d) { return compare_args(run_dir(d, "a"), run_dir(d, "b"), d, " --points 3"); },
               {0, "", "compared 2 runs"}});
  // --- what a run directory must hold
  c.push_back({"compare_no_summary", "compare a run directory without summary.json (the run did not finish)",
               [](const fs::path& d) { return compare_args(run_dir(d, "a"), run_dir(d, "b", "", ""), d); },
               {2, "", "summary.json: missing: the run did not finish"}});
  c.push_back({"compare_series_cut_mid_row", "compare a series whose last row is cut (no end of line)",
               [](const fs::path& d) { return compare_args(run_dir(d, "a"), run_dir(d, "b", "5,shear,0.05,0,0.3"), d); },
               {2, "", "series.csv: the last row has no end of line: the file was cut mid-row"}});
  c.push_back({"compare_series_cut_in_a_field", "compare a series cut inside a row's fields (fewer fields than the header)",
               [](const fs::path& d) { return compare_args(run_dir(d, "a"), run_dir(d, "b", "5,shear,0.05\n6,shear,0.06,0,0.4\n"), d); },
               {2, "line 7", "has 3 fields, the header 5"}});
  c.push_back({"compare_series_not_a_number", "compare a series with text where sin_phi is",
               [](const fs::path& d) { return compare_args(run_dir(d, "a"), run_dir(d, "b", "5,shear,0.05,0,0.3x\n"), d); },
               {2, "line 7", "sin_phi '0.3x' is not a number"}});
  c.push_back({"compare_series_nan_row", "compare a series with a nan sin_phi row (LIGGGHTS' 'no value'): skipped, compared",
               [](const fs::path& d) { return compare_args(run_dir(d, "a"), run_dir(d, "b", "5,shear,0.05,0,nan\n"), d); },
               {0, "", "compared 2 runs"}});
  c.push_back({"compare_valid_string_false", "compare a run whose summary says \"valid\": \"false\" (a string: read as valid)",
               [](const fs::path& d) {
                 return compare_args(run_dir(d, "a"), run_dir(d, "b", "", "{\"valid\": \"false\"}\n"), d);
               },
               {2, "valid", "must be true or false (JSON boolean), not \"false\""}});
  // --- the campaign report
  auto campaign = [](const fs::path& d, const std::string& summary) {
    fs::create_directories(d / "results" / "cases");
    fs::copy_file(kSource / "cases" / "paper" / "manifest.json", d / "results" / "cases" / "manifest.json");
    write_file(d / "results" / "runs" / "high_p1" / "summary.json", summary);
    return "report " + quoted(d / "results") + " --out " + quoted(d / "out");
  };
  c.push_back({"report_valid_string_false", "report a campaign whose run says \"valid\": \"false\" (counted as valid)",
               [=](const fs::path& d) { return campaign(d, "{\"valid\": \"false\", \"phi_max_deg\": 30.0, \"grains\": 1000, \"elements\": 25624}\n"); },
               {2, "", "high_p1/summary.json: key 'valid' must be true or false (a JSON boolean), not \"false\""}});
  c.push_back({"report_valid_missing", "report a campaign whose run's summary has no \"valid\"",
               [=](const fs::path& d) { return campaign(d, "{\"phi_max_deg\": 30.0, \"grains\": 1000, \"elements\": 25624}\n"); },
               {2, "", "key 'valid' must be true or false (a JSON boolean), not missing"}});
  return c;
}

TEST(CliCompareHostile, Rows) {
  ASSERT_TRUE(fs::exists(binary())) << "build the clump2d target first: " << binary();
  const fs::path work = scratch("compare");
  fs::remove_all(work);
  Log log;
  for (const Row& row : rows()) {
    const fs::path dir = work / row.name;
    fs::create_directories(dir);
    const std::string args = row.make(dir);
    Expect e = row.expect;
    if (e.code == 2) e.out = dir / "out";
    Result r = run_clump2d(args, dir);
    log.add(row.name, row.how, r);
    // `report` is a Python script that imports matplotlib before it reads anything (1.5 s on a
    // loaded machine): its refusal is held to 10 s, the rest of the checks as for the others.
    if (row.name.rfind("report_", 0) == 0 && r.seconds < 10.0) r.seconds = 0.0;
    check(row.name, r, e);
  }
  log.summary("compare and report rows");
  fs::remove_all(work);
}

}  // namespace
