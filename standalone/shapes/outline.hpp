// Grain outlines: closed simple polygons read from vertex lists or SVG paths, validated, and the
// plane-geometry helpers the rest of standalone/shapes needs (area, centroid, transforms, the
// Boost.Geometry bridge, point-to-boundary distance).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace clump2d {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

// A closed simple polygon, vertices counter-clockwise, the closing vertex not repeated.
// Units are whatever the caller says (the library files are in mm, grain types in m).
struct Outline {
  std::vector<Point> vertices;
};

// Reads an outline. Formats, chosen by extension:
//  - .csv / .txt / .dat / .xy: one vertex per line, "x y" or "x,y"; '#' starts a comment; an
//    optional header line "x_mm,y_mm" or "x_m,y_m" (or "x,y") gives the unit (default metres).
//    The ring closes implicitly; a repeated first vertex at the end is dropped.
//  - .svg: an XML file (read_svg_outline) with exactly one <path d="...">, <polygon> or closed
//    <polyline>, drawn through its transforms; or a file holding only a path string (.path).
//    Path data: M/L/H/V/Z commands, absolute or relative; the path must end with Z or at its start
//    point. Curves are rejected (flatten them first). SVG user units are taken as millimetres.
// The result is in metres, counter-clockwise, validated (see validate_outline).
// Throws InputError(file, "", reason).
Outline read_outline(const std::filesystem::path& file);

// An outline file as written, before scaling and validation: vertices in the file's own units
// (SVG mirrored to y up), the scale read_outline would apply (m per file unit: 1e-3 for "x_mm" and
// SVG, 1e-6 for "x_um", else 1), and the unit the header names: "m", "mm", "um", or "" when it
// names none (no header, "x,y", SVG). For callers that state the units themselves
// ([[assembly.shape]] units) and must refuse a header that disagrees.
struct OutlineText {
  Outline outline;
  double default_scale = 1.0;
  std::string declared_units;
};
OutlineText read_outline_unscaled(const std::filesystem::path& file);

// Parses the vertex-list format from a string (for tests and for read_outline). unit_scale is
// set to 1e-3 for an "x_mm" header, 1e-6 for "x_um", 1 otherwise; declared_units (optional) to the
// unit the header names ("mm", "um", "m", or "" for none); the vertices are returned as written.
Outline parse_vertex_list(const std::string& text, const std::string& file, double& unit_scale,
                          std::string* declared_units = nullptr);

// The outline of an SVG document, in its user units (y down, as drawn): the one shape element
// (<path d>, <polygon points>, or a <polyline> whose last point is its first), mapped through the
// `transform` of the element and of each ancestor (translate, scale, rotate, skewX, skewY, matrix;
// SVG's order: the element's own first). Comments are ignored. Refused (InputError naming file and
// line): XML that is not well-formed, a root that is not <svg>, no shape or more than one, and
// elements that draw something else (<rect>, <circle>, <use>, <text>, a nested <svg>, ...).
Outline read_svg_outline(const std::string& text, const std::string& file);

// Parses an SVG path "d" attribute of straight segments into a polygon (units as written).
Outline parse_svg_path(const std::string& d, const std::string& file);

// Checks: at least 3 distinct vertices, finite coordinates, no repeated consecutive vertices,
// simple (no self-intersection or touching), positive area. A clockwise ring is reversed, not
// rejected. Throws InputError(file, "", reason) naming the first failure.
void validate_outline(Outline& outline, const std::string& file);

// Writes "x_mm,y_mm" CSV (coordinates given in metres, written in mm), atomically.
void write_outline_csv(const Outline& outline, const std::filesystem::path& file, const std::string& comment);

// Writes text to file atomically: a temporary file in the same directory, then rename.
void write_file_atomic(const std::filesystem::path& file, const std::string& text);

// The axis-aligned bounding box of a set of points (of none: xmin > xmax).
struct Bounds {
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
};
Bounds bounds_of(const std::vector<Point>& points);
double signed_area(const std::vector<Point>& ring);  // > 0 for counter-clockwise
Point centroid(const std::vector<Point>& ring);
double perimeter(const std::vector<Point>& ring);
double equivalent_diameter(double area);  // sqrt(4 A / pi)

std::vector<Point> transformed(const std::vector<Point>& ring, double scale, double angle, Point shift);

// Distance from p to the nearest point of the closed polyline ring.
double distance_to_ring(const std::vector<Point>& ring, Point p);
bool point_in_ring(const std::vector<Point>& ring, Point p);

// Points every at most `spacing` along the ring, vertices included.
std::vector<Point> sample_ring(const std::vector<Point>& ring, double spacing);
// Exactly n points equally spaced in arc length, starting at vertex 0.
std::vector<Point> resample_ring(const std::vector<Point>& ring, int n);

std::vector<Point> convex_hull(const std::vector<Point>& ring);

// Morphological opening then closing by a disc of radius r (same units as the ring): rounds
// convex and concave corners to radius >= r. Returns the largest resulting part, counter-clockwise.
// points_per_circle sets the arc resolution (Boost.Geometry buffer, join_round).
std::vector<Point> round_corners(const std::vector<Point>& ring, double r, int points_per_circle = 144);

// Drops vertices closer than eps to the previous kept vertex and collinear vertices.
std::vector<Point> clean_ring(const std::vector<Point>& ring, double eps);

}  // namespace clump2d
