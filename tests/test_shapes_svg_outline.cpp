// SVG outline files read with an XML parser (shapes/outline_svg.cpp): a transformed square's area
// and centroid are exact (the transforms of the path and its ancestors compose in SVG's order),
// comments are not elements, only a real <path>/<polygon>/<polyline> is a shape, and more than one
// shape, other drawing elements and malformed XML are refused with the file named.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/input_error.hpp"
#include "shapes/outline.hpp"

namespace clump2d {
namespace {

std::string svg(const std::string& body) { return "<svg xmlns=\"http://www.w3.org/2000/svg\">\n" + body + "\n</svg>\n"; }
const char* kSquare = "d=\"M 0 0 H 10 V 10 H 0 Z\"";  // 10 x 10 user units, corner at the origin

void expect_square(const Outline& o, double area, double cx, double cy) {
  EXPECT_NEAR(std::abs(signed_area(o.vertices)), area, 1e-9 * area);
  const Point c = centroid(o.vertices);
  EXPECT_NEAR(c.x, cx, 1e-9);
  EXPECT_NEAR(c.y, cy, 1e-9);
}

std::string refusal(const std::string& text) {
  try {
    read_svg_outline(text, "o.svg");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "o.svg");
    return e.what();
  }
  ADD_FAILURE() << "not refused:\n" << text;
  return "";
}

TEST(SvgOutline, PathWithoutTransformIsAsWritten) {
  expect_square(read_svg_outline(svg(std::string("<path ") + kSquare + "/>"), "o.svg"), 100, 5, 5);
}

TEST(SvgOutline, AncestorTransformsComposeOutsideIn) {
  // scale(2,3) first (own), then rotate(90) (parent), then translate(100,50) (grandparent):
  // [0,20] x [0,30], centroid (10, 15) -> rotated (-15, 10) -> (85, 60); area 600.
  const std::string text = svg("<g transform=\"translate(100,50)\"><g transform=\"rotate(90)\"><path transform=\"scale(2,3)\" " +
                               std::string(kSquare) + "/></g></g>");
  expect_square(read_svg_outline(text, "o.svg"), 600, 85, 60);
}

TEST(SvgOutline, TransformListActsRightToLeft) {
  // "translate(1,2) scale(3)": scale first: centroid (15, 15) + (1, 2).
  expect_square(read_svg_outline(svg("<path transform=\"translate(1,2) scale(3)\" " + std::string(kSquare) + "/>"), "o.svg"),
                900, 16, 17);
  // "scale(3) translate(1,2)": translate first: (6, 7) * 3.
  expect_square(read_svg_outline(svg("<path transform=\"scale(3),translate(1 2)\" " + std::string(kSquare) + "/>"), "o.svg"),
                900, 18, 21);
}

TEST(SvgOutline, MatrixSkewAndRotateAboutAPoint) {
  // matrix(2 0 0 0.5 3 4): area x1, centroid (13, 6.5).
  expect_square(read_svg_outline(svg("<path transform=\"matrix(2 0 0 0.5 3 4)\" " + std::string(kSquare) + "/>"), "o.svg"),
                100, 13, 6.5);
  // skewX(45): x + y; area kept, centroid (10, 5). skewY(45): y + x: (5, 10).
  expect_square(read_svg_outline(svg("<path transform=\"skewX(45)\" " + std::string(kSquare) + "/>"), "o.svg"), 100, 10, 5);
  expect_square(read_svg_outline(svg("<path transform=\"skewY(45)\" " + std::string(kSquare) + "/>"), "o.svg"), 100, 5, 10);
  // rotate(180, 5, 5): about the square's own centre, so the centroid stays.
  expect_square(read_svg_outline(svg("<path transform=\"rotate(180 5 5)\" " + std::string(kSquare) + "/>"), "o.svg"), 100, 5, 5);
}

TEST(SvgOutline, PolygonAndClosedPolyline) {
  expect_square(read_svg_outline(svg("<polygon points=\"0,0 10,0 10,10 0,10\"/>"), "o.svg"), 100, 5, 5);
  expect_square(read_svg_outline(svg("<polyline points=\"0,0 10,0 10,10 0,10 0,0\"/>"), "o.svg"), 100, 5, 5);
  EXPECT_NE(refusal(svg("<polyline points=\"0,0 10,0 10,10 0,10\"/>")).find("not closed"), std::string::npos);
}

TEST(SvgOutline, CommentedOutPathIsNotTheOutline) {
  const std::string text = svg("<!-- <path d=\"M 0 0 L 1 0 L 1 1 Z\"/> -->\n<path transform=\"translate(20,0)\" " +
                               std::string(kSquare) + "/>");
  expect_square(read_svg_outline(text, "o.svg"), 100, 25, 5);
  EXPECT_NE(refusal(svg("<!-- <path d=\"M 0 0 L 1 0 L 1 1 Z\"/> -->")).find("has no <path>"), std::string::npos);
}

TEST(SvgOutline, TwoPathsAreRefused) {
  const std::string why = refusal(svg(std::string("<path ") + kSquare + "/>\n<g><path " + kSquare + "/></g>"));
  EXPECT_NE(why.find("2 shape elements"), std::string::npos) << why;
  EXPECT_NE(why.find("exactly one"), std::string::npos) << why;
}

TEST(SvgOutline, OnlyRealPathElements) {
  EXPECT_NE(refusal(svg(std::string("<pathology ") + kSquare + "/>")).find("has no <path>"), std::string::npos);
  expect_square(read_svg_outline(svg("<pathology d=\"M 0 0 L 1 0 L 1 1 Z\"/><path " + std::string(kSquare) + "/>"), "o.svg"),
                100, 5, 5);
}

TEST(SvgOutline, RefusesWhatItCannotDrawExactly) {
  EXPECT_NE(refusal(svg("<rect width=\"10\" height=\"10\"/>")).find("<rect> is not supported"), std::string::npos);
  EXPECT_NE(refusal(svg("<path transform=\"perspective(3)\" " + std::string(kSquare) + "/>")).find("unknown transform"),
            std::string::npos);
  EXPECT_NE(refusal(svg("<path transform=\"rotate(1e999)\" " + std::string(kSquare) + "/>")).find("non-finite"), std::string::npos);
  EXPECT_NE(refusal(svg("<path transform=\"scale(1 2 3)\" " + std::string(kSquare) + "/>")).find("3 numbers"), std::string::npos);
  EXPECT_NE(refusal("<svg><path " + std::string(kSquare) + "></svg>").find("not well-formed"), std::string::npos);
  EXPECT_NE(refusal("<html><path " + std::string(kSquare) + "/></html>").find("not an SVG file"), std::string::npos);
  EXPECT_NE(refusal(svg("<path/>")).find("has no d attribute"), std::string::npos);
}

TEST(SvgOutline, ReadOutlineMirrorsAndScalesToMetres) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("clump2d_svg_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "o.svg") << svg("<g transform=\"translate(100,50)\"><path transform=\"scale(2,3)\" " + std::string(kSquare) + "/></g>");
  const Outline o = read_outline(dir / "o.svg");
  // mm -> m, y mirrored (SVG's y points down): centroid (110, 65) mm -> (0.110, -0.065) m.
  expect_square(o, 600e-6, 0.110, -0.065);
  EXPECT_GT(signed_area(o.vertices), 0.0) << "counter-clockwise after the mirror";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace clump2d
