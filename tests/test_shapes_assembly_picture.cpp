// The assembly picture (shapes/svg_picture.cpp; issue 33 item 5): a scale bar whose length in
// pixels is its label's length at the picture's scale, a legend with a swatch per [[assembly.shape]]
// entry (or library shape) in the colour its grains are drawn in and its grain count, and the same
// picture as PNG (`--png`, rasterised by rsvg-convert at 200 dpi), from `shapes assembly` and from
// `shapes picture` of the saved CSV.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const fs::path kBinary = fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d";
const fs::path kScene = fs::path(CLUMP2D_SOURCE_DIR) / "tests" / "reference" / "scenes" / "mixture_spatial.toml";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("clump2d_test_asm_picture_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::stringstream s;
  s << std::ifstream(p, std::ios::binary).rdbuf();
  return s.str();
}

int sh(const std::string& args, const fs::path& log) {
  // Appended, not "'" + string: GCC 12 warns falsely about the latter (-Wrestrict).
  std::string cmd(1, '\'');
  cmd += kBinary.string();
  cmd += "' ";
  cmd += args;
  cmd += " > '";
  cmd += log.string();
  cmd += "' 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

double attr(const std::string& element, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(element, m, std::regex(" " + name + "=\"([-0-9.e+]+)\""))) return -1.0;
  return std::stod(m[1]);
}

// Width and height of a PNG from its IHDR chunk (0, 0 when it is not a PNG).
std::pair<std::uint32_t, std::uint32_t> png_size(const std::string& d) {
  if (d.size() < 24 || d.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || d.compare(12, 4, "IHDR") != 0) return {0, 0};
  auto be = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(d[at + static_cast<std::size_t>(k)]);
    return v;
  };
  return {be(16), be(20)};
}

void expect_picture(const std::string& svg, double cell_x_m) {
  // The cell outline is the first <rect> with a stroke; its width is cell_x at the picture's scale.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("<rect x=\"10\" y=\"10\" width=\"[^\"]+\" height=\"[^\"]+\" fill=\"none\"")));
  const double px_per_m = attr(m.str(), "width") / cell_x_m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("<g id=\"scale-bar\"><rect[^>]*/><text[^>]*>([0-9.]+) mm</text>")));
  const double label_mm = std::stod(m[1]);
  const double bar_px = attr(m.str(), "width");
  EXPECT_NEAR(bar_px / px_per_m, label_mm * 1e-3, 1e-5 * label_mm * 1e-3) << "the bar is as long as it says (6 digits)";
  EXPECT_LE(label_mm * 1e-3, 0.2 * cell_x_m + 1e-12);
  EXPECT_GE(label_mm * 1e-3, 0.2 * cell_x_m / 2.5) << "the longest 1/2/5 x 10^k within a fifth of the cell";
  // One swatch per entry, its colour the one its grains are drawn in, its count the entry's.
  std::map<std::string, int> grains_per_fill;
  const std::regex group("<g fill=\"(#[0-9a-f]{6})\" fill-opacity");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), group); it != std::sregex_iterator(); ++it) ++grains_per_fill[(*it)[1]];
  int entries = 0;
  const std::regex swatch("<rect x=\"[^\"]+\" y=\"[^\"]+\" width=\"12\" height=\"12\" fill=\"(#[0-9a-f]{6})\" fill-opacity=\"0.75\"/>"
                          "<text[^>]*>(\\w+) \\((\\d+) grains\\)</text>");
  std::map<std::string, std::string> entry_fill;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), swatch); it != std::sregex_iterator(); ++it) {
    ++entries;
    entry_fill[(*it)[2]] = (*it)[1];
    EXPECT_GE(grains_per_fill[(*it)[1]], std::stoi((*it)[3])) << (*it)[2] << ": its grains (and periodic images) in its colour";
  }
  EXPECT_EQ(entries, 3);
  EXPECT_NE(svg.find("flake (20 grains)"), std::string::npos);
  EXPECT_NE(svg.find("g07_high (15 grains)"), std::string::npos);
  EXPECT_NE(svg.find("disc (15 grains)"), std::string::npos);
  EXPECT_EQ(entry_fill.size(), 3u);
  EXPECT_NE(entry_fill["flake"], entry_fill["disc"]);
}

TEST(ShapesAssemblyPicture, ScaleBarLegendAndPng) {
  const fs::path d = scratch("assembly");
  ASSERT_EQ(sh("shapes assembly '" + kScene.string() + "' --out '" + (d / "a.csv").string() + "' --svg '" + (d / "a.svg").string() +
                   "' --png '" + (d / "a.png").string() + "'",
               d / "log"),
            0)
      << slurp(d / "log");
  std::smatch m;
  const std::string csv = slurp(d / "a.csv");
  ASSERT_TRUE(std::regex_search(csv, m, std::regex("cell_x_m=([0-9.e+-]+)")));
  const std::string svg = slurp(d / "a.svg");
  expect_picture(svg, std::stod(m[1]));
  // The PNG is the SVG at 200 dpi (SVG px are 1/96 in).
  const auto [w, h] = png_size(slurp(d / "a.png"));
  const double svg_w = attr(svg.substr(0, svg.find('>')), "width"), svg_h = attr(svg.substr(0, svg.find('>')), "height");
  EXPECT_NEAR(w, svg_w * 200.0 / 96.0, 1.5);
  EXPECT_NEAR(h, svg_h * 200.0 / 96.0, 1.5);
  // From the saved CSV: the same picture.
  ASSERT_EQ(sh("shapes picture '" + (d / "a.csv").string() + "' --svg '" + (d / "b.svg").string() + "' --png '" +
                   (d / "b.png").string() + "'",
               d / "log"),
            0)
      << slurp(d / "log");
  EXPECT_EQ(slurp(d / "b.svg"), svg);
  EXPECT_EQ(png_size(slurp(d / "b.png")), png_size(slurp(d / "a.png")));
  EXPECT_TRUE(fs::is_empty(d) || std::none_of(fs::directory_iterator(d), fs::directory_iterator(), [](const auto& e) {
    return e.path().string().find(".tmp.") != std::string::npos;
  })) << "no temporary files left";
  fs::remove_all(d.parent_path());
}

TEST(ShapesAssemblyPicture, PngOutputThatIsNotARegularFileIsRefused) {
  const fs::path d = scratch("refused");
  ASSERT_EQ(::mkfifo((d / "fifo.png").c_str(), 0600), 0);
  fs::create_symlink(d / "nowhere.png", d / "dangling.png");
  for (const char* target : {"fifo.png", "dangling.png"}) {
    EXPECT_EQ(sh("shapes assembly '" + kScene.string() + "' --png '" + (d / target).string() + "'", d / "log"), 2) << target;
    EXPECT_NE(slurp(d / "log").find("key '--png'"), std::string::npos) << slurp(d / "log");
  }
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(d / "fifo.png")));
  EXPECT_FALSE(fs::exists(d / "nowhere.png"));
  EXPECT_EQ(sh("shapes picture '" + (d / "x.csv").string() + "'", d / "log"), 2) << "neither --svg nor --png";
  fs::remove_all(d.parent_path());
}

}  // namespace
