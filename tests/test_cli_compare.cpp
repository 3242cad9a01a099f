// `clump2d compare` on synthetic runs with known differences: a run against itself (all zero), a
// curve shifted in sin(phi) and eps_v by constants (the differences are those constants), a curve
// shifted in eps_a (the peak moves by the shift), a tolerance that fails (exit 1, the key named),
// dilation at the largest common eps_a when 18 % is not reached, engine labels from summary.json,
// ensembles (mean and band, means judged against the band), bad input (exit 2), a warning when the
// runs differ in sigma3 or boundary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kBinary = std::string(CLUMP2D_BINARY_DIR) + "/bin/clump2d";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("clump2d_test_compare_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// A peaked sin(phi) curve (peak 0.6 at eps_a = 0.05, softening to 0.45) and a dilatant eps_v.
double f_sin(double x) { return 0.45 + 0.15 * std::exp(-std::pow((x - 0.05) / 0.03, 2)) + 0.3 * (1 - std::exp(-x / 0.01)) - 0.3; }
double f_epsv(double x) { return 0.4 * x - 0.002 * (1 - std::exp(-x / 0.005)); }

// Writes a run directory: series.csv with a few non-shear rows first (which must be ignored) and
// shear rows at eps_a = 0, 0.001, ..., end; summary.json with the given extra keys.
void write_run(const fs::path& dir, double end, const std::function<double(double)>& s,
               const std::function<double(double)>& v, const nlohmann::json& summary = nlohmann::json::object()) {
  fs::create_directories(dir);
  std::ofstream f(dir / "series.csv");
  f << "step,time,stage,eps_xx,eps_yy,eps_a,eps_v,sxx,syy,sxy,p,q,sin_phi,extra\n";
  char buf[512];
  for (int i = 0; i < 5; ++i) {
    std::snprintf(buf, sizeof buf, "%d,0,consolidate,0,0,%.17g,%.17g,1,1,0,1,0,%.17g,0\n", i, 0.5 * i, 9.0, 0.99);
    f << buf;
  }
  const int n = static_cast<int>(std::lround(end / 0.001));
  for (int i = 0; i <= n; ++i) {
    const double x = 0.001 * i;
    std::snprintf(buf, sizeof buf, "%d,0,shear,0,0,%.17g,%.17g,1,1,0,1,0,%.17g,0\n", 10 + i, x, v(x), s(x));
    f << buf;
  }
  std::ofstream(dir / "summary.json") << summary.dump(2);
}

struct Result {
  int code;
  nlohmann::json j;
  std::string out;
};

Result compare(const std::vector<std::string>& args, const fs::path& out, const std::string& extra = "--no-plot") {
  std::string cmd = "'" + kBinary + "' compare";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " --out '" + out.string() + "' " + extra + " > '" + (out.string() + ".log") + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  Result r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, nullptr, ""};
  std::ifstream log(out.string() + ".log");
  std::stringstream ss;
  ss << log.rdbuf();
  r.out = ss.str();
  if (fs::exists(out / "compare.json")) r.j = nlohmann::json::parse(std::ifstream(out / "compare.json"));
  return r;
}

void write_tolerance(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

const nlohmann::json& pair_of(const nlohmann::json& j, const std::string& kind) {
  for (const auto& p : j["pairs"])
    if (p["kind"] == kind) return p;
  static nlohmann::json none;
  return none;
}

}  // namespace

TEST(CliCompare, RunAgainstItselfHasZeroDifferences) {
  const fs::path d = scratch("self");
  write_run(d / "a", 0.2, f_sin, f_epsv);
  write_tolerance(d / "tol.toml",
                  "[tolerance]\npeak_sin_phi = 0.0\neps_a_at_peak = 0.0\nrms_sin_phi = 0.0\nmax_sin_phi = 0.0\n"
                  "dilation = 0.0\nrms_eps_v = 0.0\nmax_eps_v = 0.0\nresidual_phi_deg = 0.0\npeak_phi_deg = 0.0\n");
  const Result r = compare({(d / "a").string(), (d / "a").string(), "--tolerance", (d / "tol.toml").string()}, d / "out");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto& p = pair_of(r.j, "run");
  for (const char* k : {"d_sin_phi_peak", "d_eps_a_at_peak", "rms_d_sin_phi", "max_abs_d_sin_phi", "d_dilation",
                        "rms_d_eps_v", "max_abs_d_eps_v", "d_phi_residual_deg", "d_phi_max_deg"})
    EXPECT_EQ(p[k].get<double>(), 0.0) << k;
  EXPECT_EQ(p["verdict"], "pass");
  EXPECT_EQ(r.j["pass"], true);
  // The run's own scalars: peak near 0.05 (f_sin), dilation at 18 %.
  EXPECT_NEAR(r.j["runs"][0]["dilation"].get<double>(), f_epsv(0.18), 1e-12);
  EXPECT_NEAR(p["dilation_strain"].get<double>(), 0.18, 1e-15);
  for (const char* f : {"runs.csv", "pairs.csv", "curves.csv", "compare.md"}) EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
}

TEST(CliCompare, ConstantShiftGivesTheShift) {
  const fs::path d = scratch("shift");
  const double ds = 0.01, dv = 0.002;
  write_run(d / "a", 0.2, f_sin, f_epsv);
  write_run(d / "b", 0.2, [&](double x) { return f_sin(x) + ds; }, [&](double x) { return f_epsv(x) + dv; });
  const Result r = compare({(d / "a").string(), (d / "b").string()}, d / "out");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.j["pass"].is_null());  // no tolerance file: nothing judged
  const auto& p = pair_of(r.j, "run");
  EXPECT_NEAR(p["d_sin_phi_peak"].get<double>(), ds, 1e-12);
  EXPECT_NEAR(p["rms_d_sin_phi"].get<double>(), ds, 1e-12);
  EXPECT_NEAR(p["max_abs_d_sin_phi"].get<double>(), ds, 1e-12);
  EXPECT_NEAR(p["d_eps_a_at_peak"].get<double>(), 0.0, 1e-15);
  EXPECT_NEAR(p["d_dilation"].get<double>(), dv, 1e-12);
  EXPECT_NEAR(p["rms_d_eps_v"].get<double>(), dv, 1e-12);
  // Residual: asin of the mean sin(phi) over eps_a in [0.18, 0.2] (21 rows).
  double m = 0;
  for (int i = 180; i <= 200; ++i) m += f_sin(0.001 * i);
  m /= 21;
  const double expect = (std::asin(m + ds) - std::asin(m)) * 180 / M_PI;
  EXPECT_NEAR(p["d_phi_residual_deg"].get<double>(), expect, 1e-9);
  EXPECT_NEAR(p["d_phi_max_deg"].get<double>(),
              (std::asin(p["sin_phi_peak_b"].get<double>()) - std::asin(p["sin_phi_peak_a"].get<double>())) * 180 / M_PI,
              1e-12);
}

TEST(CliCompare, StrainShiftMovesThePeakByTheShift) {
  const fs::path d = scratch("xshift");
  const double dx = 0.012;
  write_run(d / "a", 0.2, f_sin, f_epsv);
  write_run(d / "b", 0.2, [&](double x) { return f_sin(x - dx); }, [&](double x) { return f_epsv(x - dx); });
  const Result r = compare({(d / "a").string(), (d / "b").string()}, d / "out");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto& p = pair_of(r.j, "run");
  // Rows are 0.001 apart and the shift is a whole number of rows: the peak row moves by dx exactly.
  EXPECT_NEAR(p["d_eps_a_at_peak"].get<double>(), dx, 1e-12);
  EXPECT_NEAR(p["d_sin_phi_peak"].get<double>(), 0.0, 1e-12);
}

TEST(CliCompare, ToleranceFailureExitsNonZeroAndNamesTheKey) {
  const fs::path d = scratch("fail");
  write_run(d / "a", 0.2, f_sin, f_epsv);
  write_run(d / "b", 0.2, [](double x) { return f_sin(x) + 0.01; }, f_epsv);
  write_tolerance(d / "tol.toml", "[tolerance]\npeak_sin_phi = 0.005\ndilation = 0.001\n");
  const Result r = compare({(d / "a").string(), (d / "b").string(), "--tolerance", (d / "tol.toml").string()}, d / "out");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(r.j["pass"], false);
  const auto& p = pair_of(r.j, "run");
  EXPECT_EQ(p["verdict"], "fail");
  bool peak_failed = false, dil_passed = false;
  for (const auto& c : p["checks"]) {
    if (c["key"] == "peak_sin_phi") peak_failed = !c["pass"].get<bool>();
    if (c["key"] == "dilation") dil_passed = c["pass"].get<bool>();
  }
  EXPECT_TRUE(peak_failed);
  EXPECT_TRUE(dil_passed);
  EXPECT_NE(r.out.find("FAIL peak_sin_phi"), std::string::npos) << r.out;
  std::ifstream md(d / "out" / "compare.md");
  std::stringstream ss;
  ss << md.rdbuf();
  EXPECT_NE(ss.str().find("**fail** (peak_sin_phi)"), std::string::npos);
  // Loose enough: pass, exit 0.
  write_tolerance(d / "tol2.toml", "[tolerance]\npeak_sin_phi = 0.0101\n");
  EXPECT_EQ(compare({(d / "a").string(), (d / "b").string(), "--tolerance", (d / "tol2.toml").string()}, d / "out2").code, 0);
}

TEST(CliCompare, DilationAtLargestCommonStrainWhenShort) {
  const fs::path d = scratch("short");
  write_run(d / "a", 0.2, f_sin, f_epsv);
  write_run(d / "b", 0.1, f_sin, [](double x) { return f_epsv(x) + 0.003; });
  const Result r = compare({(d / "a").string(), (d / "b").string()}, d / "out");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto& p = pair_of(r.j, "run");
  EXPECT_NEAR(p["dilation_strain"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(p["d_dilation"].get<double>(), 0.003, 1e-12);
  EXPECT_NEAR(p["dilation_a"].get<double>(), f_epsv(0.1), 1e-12);
  EXPECT_TRUE(r.j["runs"][1]["dilation"].is_null());  // b never reaches 18 %
}

TEST(CliCompare, EngineLabelsFromSummary) {
  const fs::path d = scratch("labels");
  write_run(d / "n", 0.05, f_sin, f_epsv);
  write_run(d / "y", 0.05, f_sin, f_epsv, {{"version", "yade 2023.02a"}});
  write_run(d / "l", 0.05, f_sin, f_epsv, {{"engine", "LIGGGHTS 3.8.0 (Debian liggghts 3.8.0+repack1)"}});
  const Result r = compare({(d / "n").string(), (d / "y").string(), (d / "l").string(), "mine=" + (d / "n").string()}, d / "out");
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_EQ(r.j["runs"].size(), 4u);
  EXPECT_EQ(r.j["runs"][0]["label"], "native");
  EXPECT_EQ(r.j["runs"][1]["label"], "yade");
  EXPECT_EQ(r.j["runs"][2]["label"], "liggghts");
  EXPECT_EQ(r.j["runs"][3]["label"], "mine");
  EXPECT_EQ(r.j["pairs"].size(), 6u);  // every pair of 4 runs
  EXPECT_EQ(r.j["ensembles"], false);
  // Runs that share a directory name are named parent/name.
  EXPECT_EQ(r.j["runs"][0]["name"], "labels/n#1");  // the same directory twice: parent/name, then #n
  EXPECT_EQ(r.j["runs"][3]["name"], "labels/n#2");
}

TEST(CliCompare, EnsemblesMeanAndBand) {
  const fs::path d = scratch("ens");
  std::vector<std::string> args;
  // native: offsets -0.01, 0, +0.01 (sd 0.01); liggghts: 0.02 +- 0.005 (sd 0.00707).
  for (double o : {-0.01, 0.0, 0.01}) {
    const fs::path p = d / ("native_" + std::to_string(static_cast<int>(std::lround(o * 1000))));
    write_run(p, 0.2, [o](double x) { return f_sin(x) + o; }, f_epsv);
    args.push_back(p.string());
  }
  for (double o : {0.015, 0.025}) {
    const fs::path p = d / ("lig_" + std::to_string(static_cast<int>(std::lround(o * 1000))));
    write_run(p, 0.2, [o](double x) { return f_sin(x) + o; }, f_epsv, {{"engine", "LIGGGHTS 3.8.0"}});
    args.push_back(p.string());
  }
  write_tolerance(d / "tol.toml", "[tolerance]\npeak_sin_phi = 0.001\nrms_sin_phi = 0.001\nband_fraction_sin_phi = 0.95\n"
                                  "[compare]\nband_sigma = 2.0\n");
  // Without --ensembles the same labels do not group: every run pair is judged.
  {
    std::vector<std::string> a = args;
    a.push_back("--tolerance");
    a.push_back((d / "tol.toml").string());
    const Result r0 = compare(a, d / "out0");
    EXPECT_EQ(r0.j["ensembles"], false);
    EXPECT_EQ(r0.j["pairs"].size(), 10u);
    EXPECT_EQ(r0.code, 1) << r0.out;  // e.g. native_-10 vs lig_25 differ by 0.035 > 0.001
  }
  args.push_back("--ensembles");
  args.push_back("--tolerance");
  args.push_back((d / "tol.toml").string());
  const Result r = compare(args, d / "out", "");  // with plots
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.j["ensembles"], true);
  const auto& e = pair_of(r.j, "ensemble");
  ASSERT_FALSE(e.is_null());
  EXPECT_NEAR(e["d_sin_phi_peak"].get<double>(), 0.02, 1e-12);
  EXPECT_NEAR(e["rms_d_sin_phi"].get<double>(), 0.02, 1e-12);
  EXPECT_NEAR(e["inside_band_sin_phi"].get<double>(), 1.0, 1e-15);
  const double band = 2.0 * std::hypot(0.01, 0.005 * std::sqrt(2.0));
  EXPECT_NEAR(e["band_d_sin_phi_peak"].get<double>(), band, 1e-9);
  EXPECT_EQ(e["verdict"], "pass");
  // Run pairs are listed for information only.
  EXPECT_EQ(pair_of(r.j, "run")["verdict"], "info");
  EXPECT_NEAR(r.j["groups"][0]["sd"]["sin_phi_max"].get<double>(), 0.01, 1e-12);
  EXPECT_TRUE(fs::exists(d / "out" / "groups.csv"));
  if (!r.j["plots"].empty()) {
    EXPECT_GT(fs::file_size(d / "out" / "sin_phi.png"), 1000u);
    EXPECT_GT(fs::file_size(d / "out" / "eps_v.png"), 1000u);
  }
  // A narrower band (k = 0.5 -> 0.0122 < 0.02): outside the band, the means fail.
  write_tolerance(d / "tol2.toml", "[tolerance]\npeak_sin_phi = 0.001\nband_fraction_sin_phi = 0.95\n[compare]\nband_sigma = 0.5\n");
  args.back() = (d / "tol2.toml").string();
  const Result r2 = compare(args, d / "out2");
  EXPECT_EQ(r2.code, 1) << r2.out;
  EXPECT_NEAR(pair_of(r2.j, "ensemble")["inside_band_sin_phi"].get<double>(), 0.0, 1e-15);
}

// An ensemble's scalars are its members' means: three native members with the same peak 0.6 at
// eps_a 0.04, 0.10 and 0.16 (a narrow triangle on 0.3) have a mean curve that peaks near 0.4, and a
// single run peaking at 0.6 must come out with d_sin_phi_peak 0 (it came out +0.2 when the peak
// was the mean curve's).
TEST(CliCompare, EnsembleScalarsAreTheMembersMeans) {
  const fs::path d = scratch("ens_peaks");
  std::vector<std::string> args;
  auto peak_at = [](double x0) {
    return [x0](double x) { return 0.3 + 0.3 * std::max(0.0, 1.0 - std::fabs(x - x0) / 0.02); };
  };
  for (double x0 : {0.04, 0.10, 0.16}) {
    const fs::path p = d / ("native_" + std::to_string(static_cast<int>(std::lround(x0 * 100))));
    write_run(p, 0.2, peak_at(x0), f_epsv);
    args.push_back(p.string());
  }
  const fs::path other = d / "other";
  write_run(other, 0.2, peak_at(0.07), f_epsv, {{"engine", "LIGGGHTS 3.8.0"}});
  args.push_back(other.string());
  write_tolerance(d / "tol.toml", "[tolerance]\npeak_sin_phi = 0.01\n[compare]\nband_sigma = 2.0\n");
  args.insert(args.end(), {"--ensembles", "--tolerance", (d / "tol.toml").string()});
  const Result r = compare(args, d / "out");
  ASSERT_TRUE(r.j.is_object()) << r.out;
  const auto& e = pair_of(r.j, "ensemble");
  ASSERT_FALSE(e.is_null()) << r.out;
  EXPECT_NEAR(e["sin_phi_peak_a"].get<double>(), 0.6, 1e-9);
  EXPECT_NEAR(e["d_sin_phi_peak"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(e["d_eps_a_at_peak"].get<double>(), 0.07 - 0.10, 1e-9);
  EXPECT_EQ(e["verdict"], "pass") << r.out;
  EXPECT_EQ(r.code, 0) << r.out;
}

TEST(CliCompare, BadInputExitsTwo) {
  const fs::path d = scratch("bad");
  write_run(d / "a", 0.2, f_sin, f_epsv);
  EXPECT_EQ(compare({(d / "a").string(), (d / "missing").string()}, d / "o1").code, 2);
  write_tolerance(d / "tol.toml", "[tolerance]\npeak_sinphi = 0.01\n");
  const Result r = compare({(d / "a").string(), (d / "a").string(), "--tolerance", (d / "tol.toml").string()}, d / "o2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("peak_sinphi"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("peak_sin_phi"), std::string::npos) << r.out;  // the valid keys are listed
  // No shear rows at all.
  fs::create_directories(d / "noshear");
  std::ofstream(d / "noshear" / "series.csv") << "step,time,stage,eps_a,eps_v,sin_phi\n0,0,compact,0,0,0\n";
  EXPECT_EQ(compare({(d / "a").string(), (d / "noshear").string()}, d / "o3").code, 2);
}

// Runs at another sigma3 or boundary are compared, but with a warning line on stderr (not on
// stdout, where the results go), in compare.md and in compare.json "warnings"; runs that agree, or
// whose summaries do not record the condition, give none.
TEST(CliCompare, WarnsWhenSigma3OrBoundaryDiffer) {
  const fs::path d = scratch("conditions");
  write_run(d / "p1", 0.05, f_sin, f_epsv, {{"sigma0_Pa", 1e6}, {"boundary", "periodic"}});
  write_run(d / "p1b", 0.05, f_sin, f_epsv, {{"sigma0_Pa", 1e6}, {"boundary", "periodic"}});
  write_run(d / "p2", 0.05, f_sin, f_epsv, {{"sigma0_Pa", 2e6}, {"boundary", "periodic"}});
  write_run(d / "c1", 0.05, f_sin, f_epsv, {{"sigma0_Pa", 1e6}, {"boundary", "circular"}});
  write_run(d / "bare", 0.05, f_sin, f_epsv);  // e.g. an older summary: nothing to compare
  auto run = [&](const std::vector<std::string>& dirs, const std::string& out, std::string& err) {
    std::string cmd = "'" + kBinary + "' compare";
    for (const auto& s : dirs) cmd += " '" + (d / s).string() + "'";
    cmd += " --no-plot --out '" + (d / out).string() + "' > '" + (d / (out + ".stdout")).string() + "' 2> '" +
           (d / (out + ".stderr")).string() + "'";
    const int rc = std::system(cmd.c_str());
    std::stringstream e, o, md;
    e << std::ifstream(d / (out + ".stderr")).rdbuf();
    o << std::ifstream(d / (out + ".stdout")).rdbuf();
    md << std::ifstream(d / out / "compare.md").rdbuf();
    err = e.str();
    EXPECT_EQ(o.str().find("WARNING"), std::string::npos) << o.str();
    return std::make_pair(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1,
                          std::make_pair(md.str(), nlohmann::json::parse(std::ifstream(d / out / "compare.json"))));
  };
  std::string err;
  auto [code, res] = run({"p1", "p1b", "bare"}, "same", err);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(err.find("WARNING"), std::string::npos) << err;
  EXPECT_EQ(res.first.find("WARNING"), std::string::npos) << res.first;
  EXPECT_TRUE(res.second["warnings"].empty());

  std::tie(code, res) = run({"p1", "p2", "bare"}, "sigma", err);
  EXPECT_EQ(code, 0);  // a warning, not a failure
  EXPECT_NE(err.find("WARNING: the runs differ in sigma3"), std::string::npos) << err;
  EXPECT_NE(err.find("p1 1 MPa, p2 2 MPa"), std::string::npos) << err;
  EXPECT_NE(err.find("not recorded: bare"), std::string::npos) << err;
  EXPECT_EQ(err.find("boundary"), std::string::npos) << err;
  EXPECT_NE(res.first.find("**WARNING: the runs differ in sigma3"), std::string::npos) << res.first;
  EXPECT_EQ(res.second["warnings"].size(), 1u);

  std::tie(code, res) = run({"p1", "c1"}, "boundary", err);
  EXPECT_EQ(code, 0);
  EXPECT_NE(err.find("WARNING: the runs differ in boundary"), std::string::npos) << err;
  EXPECT_NE(err.find("p1 periodic, c1 circular"), std::string::npos) << err;
  EXPECT_NE(res.first.find("differ in boundary"), std::string::npos) << res.first;
  ASSERT_EQ(res.second["warnings"].size(), 1u);

  std::tie(code, res) = run({"p2", "c1"}, "both", err);
  EXPECT_EQ(res.second["warnings"].size(), 2u) << err;
}
