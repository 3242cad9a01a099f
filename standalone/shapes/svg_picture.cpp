#include "shapes/svg_picture.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace clump2d {
namespace {

const char* kPalette[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7",
                          "#9c755f", "#bab0ac", "#1f77b4", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#17becf"};

std::string polygon_points(const std::vector<Point>& ring, double s, double ox, double oy) {
  std::ostringstream o;
  o.precision(6);
  for (const Point& p : ring) o << ox + s * p.x << "," << oy - s * p.y << " ";
  return o.str();
}

}  // namespace

void write_shapes_svg(const std::vector<ShapePanel>& panels, int columns, const std::filesystem::path& file) {
  columns = std::max(1, columns);
  double extent = 0;  // largest half-size of any panel, m
  for (const ShapePanel& p : panels) {
    for (const Point& q : p.outline) extent = std::max({extent, std::abs(q.x), std::abs(q.y)});
    for (const Circle& c : p.circles) extent = std::max({extent, std::abs(c.x) + c.r, std::abs(c.y) + c.r});
  }
  if (extent <= 0) extent = 1;
  const double cell = 220.0, margin = 20.0, caption = 18.0;
  const double s = (cell / 2 - margin) / extent;
  int rows = static_cast<int>((panels.size() + columns - 1) / columns);
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << columns * cell << "\" height=\"" << rows * (cell + caption)
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const ShapePanel& p = panels[k];
    double ox = static_cast<double>(k % columns) * cell + cell / 2, oy = static_cast<double>(k / columns) * (cell + caption) + cell / 2;
    o << "<g>\n";
    for (const Circle& c : p.circles)
      o << "<circle cx=\"" << ox + s * c.x << "\" cy=\"" << oy - s * c.y << "\" r=\"" << s * c.r
        << "\" fill=\"#4e79a7\" fill-opacity=\"0.25\" stroke=\"#2b4c6f\" stroke-width=\"0.8\"/>\n";
    if (!p.outline.empty())
      o << "<polygon points=\"" << polygon_points(p.outline, s, ox, oy) << "\" fill=\"none\" stroke=\"black\" stroke-width=\"1.2\"/>\n";
    o << "<text x=\"" << ox << "\" y=\"" << oy + cell / 2 + caption / 2 << "\" text-anchor=\"middle\">" << p.caption
      << "</text>\n</g>\n";
  }
  o << "</svg>\n";
  write_file_atomic(file, o.str());
}

void write_assembly_svg(const Assembly& a, const std::filesystem::path& file, double width_px) {
  const double margin = 10.0;
  const double s = (width_px - 2 * margin) / std::max(a.cell_x, 1e-12);
  const double h = a.cell_y * s + 2 * margin;
  std::ostringstream o;
  o.precision(6);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_px << "\" height=\"" << h << "\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<rect x=\"" << margin << "\" y=\"" << margin << "\" width=\"" << a.cell_x * s << "\" height=\"" << a.cell_y * s
    << "\" fill=\"none\" stroke=\"black\" stroke-width=\"1\"" << (a.boundary == "periodic" ? " stroke-dasharray=\"4 3\"" : "")
    << "/>\n";
  // A circular specimen (region = "circle"): its disc, inscribed in the square drawn above.
  if (a.boundary == "circle")
    o << "<circle cx=\"" << margin + 0.5 * a.cell_x * s << "\" cy=\"" << margin + 0.5 * a.cell_y * s << "\" r=\""
      << 0.5 * a.cell_x * s << "\" fill=\"none\" stroke=\"black\" stroke-width=\"1\"/>\n";
  const double oy = margin + a.cell_y * s;
  // A mixture's entries have names of their own: a colour per entry, in order of first appearance.
  std::map<std::string, int> entry_colour;
  if (a.series == "mixture")
    for (const GrainType& t : a.types) entry_colour.emplace(t.shape, static_cast<int>(entry_colour.size()) % 16);
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    const PlacedGrain& g = a.grains[i];
    const GrainType& t = a.types[g.type];
    int colour = 0;
    if (a.series == "mixture") colour = entry_colour[t.shape];
    else if (t.shape.size() > 1) colour = (std::atoi(t.shape.c_str() + 1) + 15) % 16;
    // Periodic images: draw the grain again across each edge it straddles.
    for (int ix = -1; ix <= 1; ++ix)
      for (int iy = -1; iy <= 1; ++iy) {
        if (a.boundary != "periodic" && (ix || iy)) continue;
        double x = g.x + ix * a.cell_x, y = g.y + iy * a.cell_y;
        if (x + t.bounding_radius < 0 || x - t.bounding_radius > a.cell_x || y + t.bounding_radius < 0 ||
            y - t.bounding_radius > a.cell_y)
          continue;
        const double c = std::cos(g.angle), sn = std::sin(g.angle);
        o << "<g fill=\"" << kPalette[colour] << "\" fill-opacity=\"0.75\" stroke=\"none\">";
        for (const Circle& ci : t.circles) {
          double wx = x + c * ci.x - sn * ci.y, wy = y + sn * ci.x + c * ci.y;
          o << "<circle cx=\"" << margin + s * wx << "\" cy=\"" << oy - s * wy << "\" r=\"" << s * ci.r << "\"/>";
        }
        o << "</g>\n";
      }
  }
  o << "</svg>\n";
  write_file_atomic(file, o.str());
}

}  // namespace clump2d
