// SVG outline files, read with a real XML parser (pugixml): comments, CDATA and processing
// instructions are not elements, so a commented-out <path> is never the outline; the one shape
// element (<path d>, <polygon points> or a closed <polyline points>) is drawn through the
// `transform` attributes of itself and of every ancestor, as a renderer would; any other count of
// shapes, or an element this reader cannot draw exactly, is refused with its line.
#include <pugixml.hpp>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "shapes/outline.hpp"

namespace clump2d {
namespace {

// The affine map x' = a x + c y + e, y' = b x + d y + f (SVG's matrix(a b c d e f)).
struct Affine {
  double a = 1, b = 0, c = 0, d = 1, e = 0, f = 0;
  Point apply(Point p) const { return {a * p.x + c * p.y + e, b * p.x + d * p.y + f}; }
};

// (l * r) applied to p is l(r(p)).
Affine compose(const Affine& l, const Affine& r) {
  return {l.a * r.a + l.c * r.b, l.b * r.a + l.d * r.b, l.a * r.c + l.c * r.d,
          l.b * r.c + l.d * r.d, l.a * r.e + l.c * r.f + l.e, l.b * r.e + l.d * r.f + l.f};
}

std::string local_name(const pugi::xml_node& n) {
  const std::string name = n.name();
  const std::size_t colon = name.find(':');
  return colon == std::string::npos ? name : name.substr(colon + 1);
}

struct SvgReader {
  const std::string& text;
  const std::string& file;

  int line_of(const pugi::xml_node& n) const {
    const std::ptrdiff_t at = n.offset_debug();
    int line = 1;
    for (std::ptrdiff_t k = 0; k < at && k < static_cast<std::ptrdiff_t>(text.size()); ++k) line += text[static_cast<std::size_t>(k)] == '\n';
    return line;
  }
  [[noreturn]] void refuse(const pugi::xml_node& n, const std::string& why) const {
    throw InputError(file, "", "SVG line " + std::to_string(line_of(n)) + ": <" + std::string(n.name()) + "> " + why);
  }

  // Numbers of an attribute: SVG separates them by whitespace and/or one comma.
  std::vector<double> numbers(const pugi::xml_node& n, const std::string& s, const char* what) const {
    std::vector<double> out;
    std::size_t i = 0;
    while (true) {
      while (i < s.size() && (std::isspace(static_cast<unsigned char>(s[i])) || s[i] == ',')) ++i;
      if (i >= s.size()) break;
      const char* start = s.c_str() + i;
      char* end = nullptr;
      const double v = std::strtod(start, &end);
      if (end == start) refuse(n, std::string("has a malformed number in ") + what + ": '" + s.substr(i, 20) + "'");
      if (!std::isfinite(v)) refuse(n, std::string("has a non-finite number in ") + what);
      out.push_back(v);
      i += static_cast<std::size_t>(end - start);
      if (out.size() > 2 * kMaxOutlineVertices + 2)
        refuse(n, "has more than " + std::to_string(kMaxOutlineVertices) + " vertices, the limit (core/input_file.hpp)");
    }
    return out;
  }

  // One element's transform list, "f1(...) f2(...)", is f1 * f2 (the rightmost acts first).
  Affine transform_of(const pugi::xml_node& n) const {
    const pugi::xml_attribute attr = n.attribute("transform");
    Affine m;
    if (!attr) return m;
    const std::string s = attr.value();
    std::size_t i = 0;
    while (true) {
      while (i < s.size() && (std::isspace(static_cast<unsigned char>(s[i])) || s[i] == ',')) ++i;
      if (i >= s.size()) break;
      const std::size_t open = s.find('(', i), close = s.find(')', i);
      if (open == std::string::npos || close == std::string::npos || close < open)
        refuse(n, "has a malformed transform: '" + s + "'");
      std::string name = s.substr(i, open - i);
      while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.pop_back();
      const std::vector<double> v = numbers(n, s.substr(open + 1, close - open - 1), "transform");
      m = compose(m, one_transform(n, name, v));
      i = close + 1;
    }
    return m;
  }

  Affine one_transform(const pugi::xml_node& n, const std::string& name, const std::vector<double>& v) const {
    const double deg = std::numbers::pi / 180.0;
    auto count = [&](std::size_t lo, std::size_t hi) {
      if (v.size() < lo || v.size() > hi) refuse(n, "has transform " + name + "() with " + std::to_string(v.size()) + " numbers");
    };
    if (name == "matrix") {
      count(6, 6);
      return {v[0], v[1], v[2], v[3], v[4], v[5]};
    }
    if (name == "translate") {
      count(1, 2);
      return {1, 0, 0, 1, v[0], v.size() > 1 ? v[1] : 0.0};
    }
    if (name == "scale") {
      count(1, 2);
      return {v[0], 0, 0, v.size() > 1 ? v[1] : v[0], 0, 0};
    }
    if (name == "rotate") {
      if (v.size() != 1 && v.size() != 3) refuse(n, "has transform rotate() with " + std::to_string(v.size()) + " numbers");
      const double c = std::cos(v[0] * deg), s = std::sin(v[0] * deg);
      const Affine r{c, s, -s, c, 0, 0};
      if (v.size() == 1) return r;
      return compose(compose(Affine{1, 0, 0, 1, v[1], v[2]}, r), Affine{1, 0, 0, 1, -v[1], -v[2]});
    }
    if (name == "skewX") {
      count(1, 1);
      return {1, 0, std::tan(v[0] * deg), 1, 0, 0};
    }
    if (name == "skewY") {
      count(1, 1);
      return {1, std::tan(v[0] * deg), 0, 1, 0, 0};
    }
    refuse(n, "has an unknown transform '" + name + "'");
  }

  // The vertices of the shape element, in its own coordinates.
  Outline shape_vertices(const pugi::xml_node& n, const std::string& kind) const {
    if (kind == "path") {
      const pugi::xml_attribute d = n.attribute("d");
      if (!d) refuse(n, "has no d attribute");
      return parse_svg_path(d.value(), file);
    }
    const pugi::xml_attribute points = n.attribute("points");
    if (!points) refuse(n, "has no points attribute");
    const std::vector<double> v = numbers(n, points.value(), "points");
    if (v.size() % 2 != 0) refuse(n, "has an odd count of numbers in points");
    Outline o;
    for (std::size_t k = 0; k + 1 < v.size(); k += 2) o.vertices.push_back({v[k], v[k + 1]});
    const bool returns = o.vertices.size() >= 2 && o.vertices.front().x == o.vertices.back().x &&
                         o.vertices.front().y == o.vertices.back().y;
    if (kind == "polyline" && !returns) refuse(n, "is not closed (its last point is not its first)");
    if (returns) o.vertices.pop_back();
    return o;
  }
};

// Elements that draw something this reader does not (a grain outline is one polygon).
bool is_other_drawing(const std::string& name) {
  for (const char* k : {"rect", "circle", "ellipse", "line", "use", "text", "image", "svg", "switch", "foreignObject"})
    if (name == k) return true;
  return false;
}

void collect(const SvgReader& r, const pugi::xml_node& node, std::vector<pugi::xml_node>& shapes) {
  for (pugi::xml_node child = node.first_child(); child; child = child.next_sibling()) {
    if (child.type() != pugi::node_element) continue;
    const std::string name = local_name(child);
    if (name == "path" || name == "polygon" || name == "polyline") shapes.push_back(child);
    else if (is_other_drawing(name))
      r.refuse(child, "is not supported in an outline file (one <path>, <polygon> or closed <polyline> only)");
    collect(r, child, shapes);
  }
}

}  // namespace

Outline read_svg_outline(const std::string& text, const std::string& file) {
  pugi::xml_document doc;
  // parse_default: no comments, no DOCTYPE internal entities (pugixml expands none), so a file
  // cannot hide an element in a comment or grow by entity expansion.
  const pugi::xml_parse_result parsed = doc.load_buffer(text.data(), text.size(), pugi::parse_default);
  if (!parsed)
    throw InputError(file, "", std::string("SVG is not well-formed XML (") + parsed.description() + " at byte " +
                                   std::to_string(parsed.offset) + ")");
  const pugi::xml_node root = doc.document_element();
  if (local_name(root) != "svg") throw InputError(file, "", "not an SVG file (the root element is <" + std::string(root.name()) + ">)");
  const SvgReader r{text, file};
  std::vector<pugi::xml_node> shapes;
  collect(r, root, shapes);
  if (shapes.empty()) throw InputError(file, "", "SVG file has no <path>, <polygon> or <polyline> element");
  if (shapes.size() > 1)
    throw InputError(file, "", "SVG file has " + std::to_string(shapes.size()) + " shape elements (lines " +
                                   std::to_string(r.line_of(shapes[0])) + " and " + std::to_string(r.line_of(shapes[1])) +
                                   "); an outline file holds exactly one");
  const pugi::xml_node shape = shapes.front();
  Outline o = r.shape_vertices(shape, local_name(shape));
  // The element's own transform acts first, then its parent's, up to the root's.
  Affine m;
  for (pugi::xml_node n = shape; n && n.type() == pugi::node_element; n = n.parent()) m = compose(r.transform_of(n), m);
  for (Point& p : o.vertices) {
    p = m.apply(p);
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) r.refuse(shape, "has a vertex that is not finite after its transforms");
  }
  return o;
}

}  // namespace clump2d
