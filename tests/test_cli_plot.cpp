// `clump2d plot` (validation/plot_run.py) on synthetic run directories of the three engines: the
// four figures (q, eps_v, sin(phi) against eps_a; the p-q stress path) as PNG at 300 dpi and SVG,
// legends naming each run's series, sigma3 and engine (read from summary.json), the failure line
// on the stress path, the INVALID watermark and warning for an invalid run. Issue 33 item 5: the
// time series of a run without a shear stage, line styles per run, a mixture's legend, the shear
// stage on p-q, --label, --panels, --smooth, --format pdf.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const std::string kBinary = std::string(CLUMP2D_BINARY_DIR) + "/bin/clump2d";
const char* kFigures[] = {"sin_phi", "eps_v", "q", "pq"};

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("clump2d_test_plot_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::stringstream s;
  s << std::ifstream(p, std::ios::binary).rdbuf();
  return s.str();
}

// A run: consolidation rows (p from 0 to sigma3, q = 0), then shear rows whose sin(phi) rises to a
// peak; the stresses are consistent (s3 = sigma3, s1 from sin(phi)), as the engines write them.
void write_run(const fs::path& dir, double sigma3, const std::string& series, const nlohmann::json& extra) {
  fs::create_directories(dir);
  std::ofstream f(dir / "series.csv");
  f << "step,time,stage,eps_xx,eps_yy,eps_a,eps_v,sxx,syy,sxy,p,q,sin_phi\n";
  for (int i = 0; i < 10; ++i) {
    const double p = sigma3 * i / 9.0;
    f << i << ",0,consolidate,0,0,0,0," << p << "," << p << ",0," << p << ",0,0\n";
  }
  for (int i = 0; i <= 100; ++i) {
    const double x = 0.002 * i, s = 0.6 * (1 - std::exp(-x / 0.01)) - 0.5 * x;
    const double s1 = sigma3 * (1 + s) / (1 - s);
    f << 100 + i << ",0,shear,0,0," << x << "," << 0.3 * x << "," << sigma3 << "," << s1 << ",0," << (s1 + sigma3) / 2
      << "," << (s1 - sigma3) / 2 << "," << s << "\n";
  }
  nlohmann::json j = {{"scene", dir.filename().string()}, {"version", "0.1.0"}, {"sigma0_Pa", sigma3},
                      {"boundary", "periodic"}, {"phi_max_deg", 33.0},
                      {"grain_types", {"g01_" + series + "_f0.02_d12.5mm", "g02_" + series + "_f0.02_d20mm"}}};
  if (extra.is_object()) j.update(extra);  // ({} is null, not an empty object)
  std::ofstream(dir / "summary.json") << j.dump(2);
}

// 'path' for the shell. (Appending, not "'" + string: GCC 12 warns falsely about the latter, -Wrestrict.)
std::string quote(const fs::path& p) {
  std::string s(1, '\'');
  s += p.string();
  s += '\'';
  return s;
}

int plot(const std::string& args, const fs::path& log) {
  std::string cmd = quote(kBinary);
  cmd += " plot ";
  cmd += args;
  cmd += " > ";
  cmd += quote(log);
  cmd += " 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Pixels per metre of a PNG's pHYs chunk (0 when absent); 300 dpi = 11811 px/m.
std::uint32_t png_pixels_per_metre(const fs::path& p) {
  const std::string d = slurp(p);
  const auto at = d.find("pHYs");
  if (at == std::string::npos || at + 8 > d.size()) return 0;
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(d[at + 4 + k]);
  return v;
}

TEST(CliPlot, OneRunFourFiguresAt300DpiWithSvg) {
  const fs::path d = scratch("one");
  write_run(d / "high_p1", 1e6, "high", {});
  ASSERT_EQ(plot(quote(d / "high_p1"), d / "log"), 0) << slurp(d / "log");
  for (const char* f : kFigures) {
    const fs::path png = d / "high_p1" / (std::string(f) + ".png"), svg = d / "high_p1" / (std::string(f) + ".svg");
    ASSERT_TRUE(fs::exists(png)) << png;
    ASSERT_TRUE(fs::exists(svg)) << svg;
    EXPECT_EQ(png_pixels_per_metre(png), 11811u) << png;  // 300 dpi
    const std::string text = slurp(svg);
    // The legend names the series, sigma3 and the engine (SVG text is kept as text).
    EXPECT_NE(text.find("high, σ3 = 1 MPa, clump2d 0.1.0"), std::string::npos) << f;
    EXPECT_EQ(text.find("INVALID"), std::string::npos) << f;
  }
  EXPECT_NE(slurp(d / "high_p1" / "pq.svg").find("q = p sin φ_max"), std::string::npos);
  EXPECT_NE(slurp(d / "high_p1" / "q.svg").find("(MPa)"), std::string::npos);
}

TEST(CliPlot, OverlayNamesEachEngineAndMarksInvalid) {
  const fs::path d = scratch("overlay");
  write_run(d / "native", 1e6, "high", {});
  write_run(d / "yade", 2e6, "round", {{"version", "yade 2023.02a"}});
  write_run(d / "lig", 500e3, "medium",
            {{"engine", "LIGGGHTS 3.8.0 (Debian liggghts 3.8.0+repack1)"}, {"valid", false},
             {"invalid_reasons", {"stage consolidate ended on its step cap"}}});
  std::string args = quote(d / "native");
  for (const char* r : {"yade", "lig"}) {
    args += ' ';
    args += quote(d / r);
  }
  args += " --out ";
  args += quote(d / "out");
  ASSERT_EQ(plot(args, d / "log"), 0) << slurp(d / "log");
  const std::string log = slurp(d / "log");
  EXPECT_NE(log.find("WARNING"), std::string::npos) << log;
  EXPECT_NE(log.find("step cap"), std::string::npos) << log;
  for (const char* f : kFigures) {
    const std::string text = slurp(d / "out" / (std::string(f) + ".svg"));
    EXPECT_NE(text.find("high, σ3 = 1 MPa, clump2d 0.1.0"), std::string::npos) << f;
    EXPECT_NE(text.find("round, σ3 = 2 MPa, YADE 2023.02a"), std::string::npos) << f;
    EXPECT_NE(text.find("medium, σ3 = 0.5 MPa, LIGGGHTS 3.8.0"), std::string::npos) << f;
    EXPECT_NE(text.find("[INVALID]"), std::string::npos) << f;
    EXPECT_NE(text.find("INVALID RESULT"), std::string::npos) << f;  // the watermark
    EXPECT_EQ(png_pixels_per_metre(d / "out" / (std::string(f) + ".png")), 11811u) << f;
  }
}

TEST(CliPlot, SeriesFromTheSceneNameWhenNoGrainTypes) {
  const fs::path d = scratch("noname");
  write_run(d / "round_p0.5", 5e5, "round", {{"grain_types", nlohmann::json::array()}, {"scene", "round_p0.5"}});
  ASSERT_EQ(plot(quote(d / "round_p0.5"), d / "log"), 0) << slurp(d / "log");
  EXPECT_NE(slurp(d / "round_p0.5" / "sin_phi.svg").find("round, σ3 = 0.5 MPa"), std::string::npos);
}

// A run without a shear stage (a box of grains under gravity, say): time, stage and the
// observables of series.csv; `nan_rows` rows of kinetic written as nan (another engine's gaps).
void write_time_run(const fs::path& dir, int nan_rows = 0) {
  fs::create_directories(dir);
  std::ofstream f(dir / "series.csv");
  f << "step,time,stage,sxx,syy,sxy,p,q,coordination,unbalanced,kinetic,elastic,boundary_work,gravity_work,"
       "friction_dissipation,energy_error\n";
  for (int i = 0; i <= 40; ++i) {
    const double t = 0.001 * i, k = 2.0 * std::exp(-t / 0.01);
    f << i * 100 << "," << t << "," << (i < 20 ? "settle" : "rest") << "," << 1e5 * t << "," << 2e5 * t << ",0,"
      << 1.5e5 * t << "," << 0.5e5 * t << "," << 3.0 * (1 - std::exp(-t / 0.005)) << "," << 0.5 * std::exp(-t / 0.008) << ",";
    if (i >= 10 && i < 10 + nan_rows) f << "nan";
    else f << k;
    f << "," << 0.1 * t << ",0," << 4.7 * t << "," << 2.0 - k << ",1e-15\n";
  }
  std::ofstream(dir / "summary.json") << nlohmann::json({{"scene", dir.filename().string()}, {"version", "0.1.0"},
                                                         {"valid", true}}).dump(2);
}

TEST(CliPlot, TimeSeriesOfARunWithoutAShearStage) {
  const fs::path d = scratch("time");
  write_time_run(d / "pile");
  ASSERT_EQ(plot(quote(d / "pile"), d / "log"), 0) << slurp(d / "log");
  for (const char* f : {"energy", "coordination", "stress", "unbalanced"}) {
    const std::string svg = slurp(d / "pile" / (std::string(f) + ".svg"));
    ASSERT_FALSE(svg.empty()) << f;
    EXPECT_TRUE(fs::exists(d / "pile" / (std::string(f) + ".png"))) << f;
    EXPECT_NE(svg.find("time (s)"), std::string::npos) << f;
    EXPECT_NE(svg.find("settle"), std::string::npos) << f << ": the stage change is marked";
  }
  const std::string energy = slurp(d / "pile" / "energy.svg");
  for (const char* term : {"kinetic", "elastic", "gravity work", "friction dissipation", "ledger error"})
    EXPECT_NE(energy.find(term), std::string::npos) << term;
  EXPECT_EQ(energy.find("boundary work"), std::string::npos) << "a ledger term that is 0 throughout is left out";
  EXPECT_NE(slurp(d / "pile" / "stress.svg").find("(MPa)"), std::string::npos);
  EXPECT_NE(slurp(d / "pile" / "coordination.svg").find("clump2d 0.1.0 — pile"), std::string::npos)
      << "the legend names the run";
}

TEST(CliPlot, RunsDifferByLineStyleAndTheShearStageIsMarkedOnPq) {
  const fs::path d = scratch("styles");
  write_run(d / "a", 1e6, "high", {});
  write_run(d / "b", 1e6, "round", {});
  ASSERT_EQ(plot(quote(d / "a") + " " + quote(d / "b") + " --out " + quote(d / "out"), d / "log"), 0) << slurp(d / "log");
  // The second run's curve is dashed: a stroke-dasharray in the SVG (the first is solid).
  EXPECT_NE(slurp(d / "out" / "sin_phi.svg").find("stroke-dasharray"), std::string::npos);
  const std::string pq = slurp(d / "out" / "pq.svg");
  EXPECT_NE(pq.find("shear start"), std::string::npos) << "the shear stage is marked on p-q";
  EXPECT_NE(pq.find("consolidation (dashed)"), std::string::npos);
}

TEST(CliPlot, AMixtureLegendNamesItsEntries) {
  const fs::path d = scratch("mixture");
  write_run(d / "mix", 1e6, "x", {{"grain_types", {"flake_c0.06_d17.96mm", "disc_d19.8mm"}}, {"scene", "mixture"}});
  std::ofstream(d / "mix" / "assembly.csv")
      << "# clump2d assembly v2: one row per grain\n# cell_x_m=0.1 cell_y_m=0.1 boundary=periodic series=mixture\n"
         "# types and circles: assembly.types.csv\n# mixture fraction_by=mass shapes=2 (per entry)\n"
         "# shape 0 name=flake outline=cases/outlines/flake.csv units=mm fraction=0.7 grains=20\n"
         "# shape 1 name=disc disc=true fraction=0.3 grains=15\ngrain,type,shape,series,x_m,y_m,angle_rad,scale,d_eq_m\n";
  ASSERT_EQ(plot(quote(d / "mix"), d / "log"), 0) << slurp(d / "log");
  const std::string svg = slurp(d / "mix" / "sin_phi.svg");
  EXPECT_NE(svg.find("mixture (flake 70 %, disc 30 % by mass), σ3 = 1 MPa"), std::string::npos) << "legend";
  EXPECT_EQ(svg.find("series ?"), std::string::npos);
}

TEST(CliPlot, LabelPanelsSmoothAndPdf) {
  const fs::path d = scratch("options");
  write_run(d / "a", 1e6, "high", {});
  write_run(d / "b", 2e6, "high", {{"valid", false}, {"invalid_reasons", {"stage shear ended on its step cap"}}});
  ASSERT_EQ(plot(quote(d / "a") + " " + quote(d / "b") + " --out " + quote(d / "out") +
                     " --label 'dense, run 1' --label 'loose, run 2' --panels pq,sin_phi,energy --smooth 5 --format pdf,svg",
                 d / "log"),
            0)
      << slurp(d / "log");
  for (const char* f : {"pq", "sin_phi", "energy", "panels"}) {
    const std::string pdf = slurp(d / "out" / (std::string(f) + ".pdf"));
    EXPECT_EQ(pdf.rfind("%PDF", 0), 0u) << f;
    const std::string svg = slurp(d / "out" / (std::string(f) + ".svg"));
    EXPECT_NE(svg.find("dense, run 1"), std::string::npos) << f;
    EXPECT_NE(svg.find("loose, run 2 [INVALID]"), std::string::npos) << f << ": a label cannot hide [INVALID]";
    EXPECT_NE(svg.find("smoothed over 5 rows"), std::string::npos) << f;
    EXPECT_FALSE(fs::exists(d / "out" / (std::string(f) + ".png"))) << f;
  }
  EXPECT_FALSE(fs::exists(d / "out" / "q.svg")) << "only the panels asked for";
  const std::string panels = slurp(d / "out" / "panels.svg");
  EXPECT_NE(panels.find("(c)"), std::string::npos) << "three panels, labelled (a) (b) (c)";
}

TEST(CliPlot, NonFiniteValuesAreGapsAndCounted) {
  const fs::path d = scratch("nan");
  write_time_run(d / "pile", 3);
  ASSERT_EQ(plot(quote(d / "pile") + " --panels energy", d / "log"), 0) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("not finite numbers, drawn as gaps: kinetic (3 rows)"), std::string::npos) << slurp(d / "log");
  EXPECT_NE(slurp(d / "pile" / "energy.svg").find("kinetic"), std::string::npos);
}

}  // namespace
