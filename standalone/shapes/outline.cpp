#include "shapes/outline.hpp"

#include <algorithm>

// Boost.Geometry 1.74 trips GCC 12's -Wmaybe-uninitialized inside its envelope code (a known
// false positive) and includes a deprecated Boost header; both are outside our code.
#define BOOST_ALLOW_DEPRECATED_HEADERS
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <cctype>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "core/input_error.hpp"
#include "core/input_file.hpp"

namespace clump2d {
namespace {

namespace bg = boost::geometry;
using BgPoint = bg::model::d2::point_xy<double>;
using BgPolygon = bg::model::polygon<BgPoint, false, true>;  // counter-clockwise, closed
using BgMulti = bg::model::multi_polygon<BgPolygon>;

BgPolygon to_bg(const std::vector<Point>& ring) {
  BgPolygon poly;
  for (const Point& p : ring) poly.outer().emplace_back(p.x, p.y);
  if (!ring.empty()) poly.outer().emplace_back(ring.front().x, ring.front().y);
  return poly;
}

std::vector<Point> from_bg(const BgPolygon& poly) {
  std::vector<Point> ring;
  const auto& outer = poly.outer();
  for (std::size_t i = 0; i + 1 < outer.size(); ++i) ring.push_back({outer[i].x(), outer[i].y()});
  return ring;
}

std::string trim(const std::string& s) {
  std::size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  std::size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

std::string read_text(const std::filesystem::path& file) {
  return read_input_file(file, "outline file", kMaxOutlineBytes);
}

void check_vertex_count(const Outline& o, const std::string& file) {
  if (o.vertices.size() > kMaxOutlineVertices)
    throw InputError(file, "", "outline has more than " + std::to_string(kMaxOutlineVertices) +
                                   " vertices, the limit (core/input_file.hpp)");
}

}  // namespace

Outline parse_vertex_list(const std::string& text, const std::string& file, double& unit_scale,
                          std::string* declared_units) {
  Outline out;
  unit_scale = 1.0;
  if (declared_units) declared_units->clear();
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool seen_data = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    line = trim(line);
    if (line.empty()) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::replace(line.begin(), line.end(), ';', ' ');
    std::istringstream fields(line);
    std::string a, b, extra;
    fields >> a >> b;
    char* end_a = nullptr;
    char* end_b = nullptr;
    double x = std::strtod(a.c_str(), &end_a);
    double y = b.empty() ? 0.0 : std::strtod(b.c_str(), &end_b);
    bool numeric = !a.empty() && !b.empty() && *end_a == '\0' && *end_b == '\0';
    if (!numeric) {
      if (seen_data || lineno > 50)
        throw InputError(file, "", "line " + std::to_string(lineno) + ": expected two numbers 'x y', got '" + line + "'");
      std::string lower = line;
      for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      std::string unit;  // "" for a header naming no unit ("x,y")
      if (lower.find("_mm") != std::string::npos) unit = "mm";
      else if (lower.find("_um") != std::string::npos) unit = "um";
      else if (lower.find("_m") != std::string::npos) unit = "m";
      else if (lower.find('x') == std::string::npos)
        throw InputError(file, "", "line " + std::to_string(lineno) + ": unrecognised header '" + line + "' (want x_mm,y_mm or x_m,y_m)");
      unit_scale = unit == "mm" ? 1e-3 : unit == "um" ? 1e-6 : 1.0;
      if (declared_units) *declared_units = unit;
      continue;
    }
    if (fields >> extra)
      throw InputError(file, "", "line " + std::to_string(lineno) + ": more than two columns");
    seen_data = true;
    out.vertices.push_back({x, y});
    check_vertex_count(out, file);
  }
  if (out.vertices.size() >= 2) {
    const Point& f = out.vertices.front();
    const Point& l = out.vertices.back();
    if (f.x == l.x && f.y == l.y) out.vertices.pop_back();
  }
  return out;
}

Outline parse_svg_path(const std::string& d, const std::string& file) {
  Outline out;
  std::size_t i = 0;
  auto skip = [&] {
    while (i < d.size() && (std::isspace(static_cast<unsigned char>(d[i])) || d[i] == ',')) ++i;
  };
  auto number = [&](double& v) {
    skip();
    if (i >= d.size()) return false;
    const char* start = d.c_str() + i;
    char* end = nullptr;
    v = std::strtod(start, &end);
    if (end == start) return false;
    i += static_cast<std::size_t>(end - start);
    return true;
  };
  char cmd = 0;
  Point cur{0, 0}, start{0, 0};
  bool closed = false, started = false;
  while (true) {
    skip();
    if (i >= d.size()) break;
    char c = d[i];
    if (std::isalpha(static_cast<unsigned char>(c))) {
      cmd = c;
      ++i;
      if (cmd == 'Z' || cmd == 'z') {
        closed = true;
        cur = start;
        skip();
        if (i < d.size())
          throw InputError(file, "", "SVG path: only one closed subpath is supported (text after Z)");
        break;
      }
      if (std::string("MmLlHhVv").find(cmd) == std::string::npos)
        throw InputError(file, "", std::string("SVG path: command '") + cmd +
                                       "' not supported (only straight segments M L H V Z; flatten curves first)");
      if (started && (cmd == 'M' || cmd == 'm'))
        throw InputError(file, "", "SVG path: only one subpath is supported");
      continue;
    }
    if (cmd == 0) throw InputError(file, "", "SVG path: must start with M");
    double a = 0, b = 0;
    bool rel = std::islower(static_cast<unsigned char>(cmd));
    switch (std::tolower(static_cast<unsigned char>(cmd))) {
      case 'm':
      case 'l':
        if (!number(a) || !number(b)) throw InputError(file, "", "SVG path: expected a coordinate pair");
        cur = rel ? Point{cur.x + a, cur.y + b} : Point{a, b};
        if (!started) start = cur;
        started = true;
        if (cmd == 'm') cmd = 'l';
        if (cmd == 'M') cmd = 'L';
        break;
      case 'h':
        if (!number(a)) throw InputError(file, "", "SVG path: expected a number after H");
        cur.x = rel ? cur.x + a : a;
        break;
      case 'v':
        if (!number(a)) throw InputError(file, "", "SVG path: expected a number after V");
        cur.y = rel ? cur.y + a : a;
        break;
      default:
        break;
    }
    out.vertices.push_back(cur);
    check_vertex_count(out, file);
  }
  if (out.vertices.size() >= 2) {
    const Point& f = out.vertices.front();
    const Point& l = out.vertices.back();
    if (std::hypot(f.x - l.x, f.y - l.y) <= 1e-12 * (1 + std::abs(f.x) + std::abs(f.y))) {
      out.vertices.pop_back();
      closed = true;
    }
  }
  if (!closed) throw InputError(file, "", "SVG path is not closed (end with Z or return to the start point)");
  return out;
}

void validate_outline(Outline& outline, const std::string& file) {
  auto& v = outline.vertices;
  check_vertex_count(outline, file);
  for (const Point& p : v) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw InputError(file, "", "outline has a non-finite coordinate");
    // Boost.Geometry's robust intersection policy rescales to 64-bit integers and throws
    // boost::numeric::positive_overflow on huge coordinates (found by fuzz/fuzz_scene_reader.cpp):
    // no grain outline is a kilometre across in any unit, so say so here.
    if (std::fabs(p.x) > 1e6 || std::fabs(p.y) > 1e6)
      throw InputError(file, "", "outline coordinate out of range (|x|, |y| <= 1e6 in the file's units)");
  }
  if (v.size() < 3)
    throw InputError(file, "", "outline has " + std::to_string(v.size()) + " vertices; a polygon needs at least 3");
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Point& a = v[k];
    const Point& b = v[(k + 1) % v.size()];
    if (a.x == b.x && a.y == b.y)
      throw InputError(file, "", "outline repeats vertex " + std::to_string(k) + " (" + std::to_string(a.x) + ", " +
                                     std::to_string(a.y) + ")");
  }
  double area = signed_area(v);
  if (area < 0) {
    std::reverse(v.begin(), v.end());
    area = -area;
  }
  bool collinear = true;
  for (std::size_t k = 2; k < v.size() && collinear; ++k)
    collinear = (v[1].x - v[0].x) * (v[k].y - v[0].y) - (v[1].y - v[0].y) * (v[k].x - v[0].x) == 0.0;
  if (collinear) throw InputError(file, "", "outline has zero area (all vertices on one line)");
  BgPolygon poly = to_bg(v);
  // Simplicity first: a figure-eight has zero signed area, and "crosses itself" is the useful reason.
  if (bg::intersects(poly) || !bg::is_simple(poly)) throw InputError(file, "", "outline is not a simple polygon (it crosses or touches itself)");
  if (!(area > 0)) throw InputError(file, "", "outline has zero area");
  std::string message;
  if (!bg::is_valid(poly, message))
    throw InputError(file, "", "outline is not a simple polygon (" + message + ")");
}

OutlineText read_outline_unscaled(const std::filesystem::path& file) {
  std::string text = read_text(file);
  std::string ext = file.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  OutlineText r;
  if (ext == ".svg") {
    r.outline = read_svg_outline(text, file.string());
    r.default_scale = 1e-3;
    // SVG's y axis points down: mirror so that the outline is seen as drawn.
    for (Point& q : r.outline.vertices) q.y = -q.y;
  } else if (ext == ".path") {
    r.outline = parse_svg_path(text, file.string());
    r.default_scale = 1e-3;
    for (Point& q : r.outline.vertices) q.y = -q.y;
  } else {
    r.outline = parse_vertex_list(text, file.string(), r.default_scale, &r.declared_units);
  }
  return r;
}

Outline read_outline(const std::filesystem::path& file) {
  OutlineText r = read_outline_unscaled(file);
  Outline out = std::move(r.outline);
  for (Point& q : out.vertices) {
    q.x *= r.default_scale;
    q.y *= r.default_scale;
  }
  validate_outline(out, file.string());
  return out;
}

// write_file_atomic (declared in outline.hpp) is defined once, in core/state_io.cpp.

void write_outline_csv(const Outline& outline, const std::filesystem::path& file, const std::string& comment) {
  std::ostringstream out;
  out.precision(9);
  std::istringstream lines(comment);
  std::string line;
  while (std::getline(lines, line)) out << "# " << line << "\n";
  out << "x_mm,y_mm\n";
  for (const Point& p : outline.vertices) out << p.x * 1e3 << "," << p.y * 1e3 << "\n";
  write_file_atomic(file, out.str());
}

Bounds bounds_of(const std::vector<Point>& points) {
  Bounds b;
  for (const Point& p : points) {
    b.xmin = std::min(b.xmin, p.x);
    b.xmax = std::max(b.xmax, p.x);
    b.ymin = std::min(b.ymin, p.y);
    b.ymax = std::max(b.ymax, p.y);
  }
  return b;
}

double signed_area(const std::vector<Point>& ring) {
  double a = 0;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    const Point& p = ring[i];
    const Point& q = ring[(i + 1) % n];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

Point centroid(const std::vector<Point>& ring) {
  double a = 0, cx = 0, cy = 0;
  // Relative to the first vertex, to keep the cross products well conditioned far from the origin.
  const Point o = ring.empty() ? Point{} : ring.front();
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    Point p{ring[i].x - o.x, ring[i].y - o.y};
    Point q{ring[(i + 1) % n].x - o.x, ring[(i + 1) % n].y - o.y};
    double c = p.x * q.y - q.x * p.y;
    a += c;
    cx += (p.x + q.x) * c;
    cy += (p.y + q.y) * c;
  }
  if (a == 0) return o;
  return {o.x + cx / (3 * a), o.y + cy / (3 * a)};
}

double perimeter(const std::vector<Point>& ring) {
  double s = 0;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i)
    s += std::hypot(ring[(i + 1) % n].x - ring[i].x, ring[(i + 1) % n].y - ring[i].y);
  return s;
}

double equivalent_diameter(double area) { return std::sqrt(4.0 * area / std::numbers::pi); }

std::vector<Point> transformed(const std::vector<Point>& ring, double scale, double angle, Point shift) {
  const double c = std::cos(angle), s = std::sin(angle);
  std::vector<Point> out;
  out.reserve(ring.size());
  for (const Point& p : ring)
    out.push_back({shift.x + scale * (c * p.x - s * p.y), shift.y + scale * (s * p.x + c * p.y)});
  return out;
}

double distance_to_ring(const std::vector<Point>& ring, Point p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    const Point& a = ring[i];
    const Point& b = ring[(i + 1) % n];
    double ex = b.x - a.x, ey = b.y - a.y;
    double len2 = ex * ex + ey * ey;
    double t = len2 > 0 ? ((p.x - a.x) * ex + (p.y - a.y) * ey) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    double dx = a.x + t * ex - p.x, dy = a.y + t * ey - p.y;
    best = std::min(best, dx * dx + dy * dy);
  }
  return std::sqrt(best);
}

bool point_in_ring(const std::vector<Point>& ring, Point p) {
  bool in = false;
  for (std::size_t i = 0, n = ring.size(), j = n - 1; i < n; j = i++) {
    const Point& a = ring[i];
    const Point& b = ring[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

std::vector<Point> sample_ring(const std::vector<Point>& ring, double spacing) {
  std::vector<Point> out;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    const Point& a = ring[i];
    const Point& b = ring[(i + 1) % n];
    double len = std::hypot(b.x - a.x, b.y - a.y);
    int m = std::max(1, static_cast<int>(std::ceil(len / spacing)));
    for (int k = 0; k < m; ++k) {
      double t = static_cast<double>(k) / m;
      out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
    }
  }
  return out;
}

std::vector<Point> resample_ring(const std::vector<Point>& ring, int n) {
  const double total = perimeter(ring);
  std::vector<Point> out;
  out.reserve(n);
  double step = total / n, next = 0.0, walked = 0.0;
  for (std::size_t i = 0, m = ring.size(); i < m && static_cast<int>(out.size()) < n; ++i) {
    const Point& a = ring[i];
    const Point& b = ring[(i + 1) % m];
    double len = std::hypot(b.x - a.x, b.y - a.y);
    while (next <= walked + len && static_cast<int>(out.size()) < n) {
      double t = len > 0 ? (next - walked) / len : 0.0;
      out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
      next += step;
    }
    walked += len;
  }
  while (static_cast<int>(out.size()) < n) out.push_back(ring.front());
  return out;
}

std::vector<Point> convex_hull(const std::vector<Point>& ring) {
  BgPolygon hull;
  bg::convex_hull(to_bg(ring), hull);
  std::vector<Point> out = from_bg(hull);
  if (signed_area(out) < 0) std::reverse(out.begin(), out.end());
  return out;
}

std::vector<Point> round_corners(const std::vector<Point>& ring, double r, int points_per_circle) {
  if (r <= 0) return ring;
  namespace bs = bg::strategy::buffer;
  bs::join_round join(static_cast<std::size_t>(points_per_circle));
  bs::end_round end(static_cast<std::size_t>(points_per_circle));
  bs::point_circle circle(static_cast<std::size_t>(points_per_circle));
  bs::side_straight side;
  auto buffer = [&](const BgMulti& in, double distance) {
    BgMulti out;
    bg::buffer(in, out, bs::distance_symmetric<double>(distance), side, join, end, circle);
    return out;
  };
  BgMulti shape;
  shape.push_back(to_bg(ring));
  // Opening (erode, dilate) rounds convex corners; closing (dilate, erode) rounds concave ones.
  BgMulti opened = buffer(buffer(shape, -r), r);
  BgMulti closed = buffer(buffer(opened, r), -r);
  if (closed.empty()) return {};
  std::size_t best = 0;
  for (std::size_t i = 1; i < closed.size(); ++i)
    if (bg::area(closed[i]) > bg::area(closed[best])) best = i;
  std::vector<Point> out = from_bg(closed[best]);
  if (signed_area(out) < 0) std::reverse(out.begin(), out.end());
  return clean_ring(out, 1e-9 * std::sqrt(std::abs(signed_area(out))));
}

std::vector<Point> clean_ring(const std::vector<Point>& ring, double eps) {
  std::vector<Point> out;
  for (const Point& p : ring) {
    if (!out.empty() && std::hypot(p.x - out.back().x, p.y - out.back().y) <= eps) continue;
    out.push_back(p);
  }
  while (out.size() > 1 && std::hypot(out.front().x - out.back().x, out.front().y - out.back().y) <= eps) out.pop_back();
  // Remove exactly collinear vertices (zero turn), which Boost's buffer sometimes emits.
  bool changed = true;
  while (changed && out.size() > 3) {
    changed = false;
    for (std::size_t i = 0; i < out.size() && out.size() > 3; ++i) {
      const Point& a = out[(i + out.size() - 1) % out.size()];
      const Point& b = out[i];
      const Point& c = out[(i + 1) % out.size()];
      double cross = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
      double scale = std::hypot(b.x - a.x, b.y - a.y) * std::hypot(c.x - b.x, c.y - b.y);
      if (std::abs(cross) <= 1e-14 * scale && ((b.x - a.x) * (c.x - b.x) + (b.y - a.y) * (c.y - b.y)) > 0) {
        out.erase(out.begin() + static_cast<long>(i));
        changed = true;
      }
    }
  }
  return out;
}

}  // namespace clump2d
