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

namespace {

// A legend entry per shape: the [[assembly.shape]] entry of a mixture, else the library shape
// (g01 ... g16); colours in order of first appearance for a mixture, by shape number otherwise.
struct LegendEntry {
  std::string name;
  int colour = 0;
  std::size_t grains = 0;
};

int shape_colour(const Assembly& a, const GrainType& t, std::map<std::string, int>& entry_colour) {
  if (a.series == "mixture") return entry_colour.emplace(t.shape, static_cast<int>(entry_colour.size()) % 16).first->second;
  return t.shape.size() > 1 ? (std::atoi(t.shape.c_str() + 1) + 15) % 16 : 0;
}

// The longest 1, 2 or 5 x 10^k m not above `at_most` (m), and its text in m, mm or um.
double scale_bar_length(double at_most) {
  const double decade = std::pow(10.0, std::floor(std::log10(at_most)));
  for (double f : {5.0, 2.0, 1.0})
    if (f * decade <= at_most) return f * decade;
  return decade;
}

std::string length_text(double m) {
  std::ostringstream o;
  o.precision(3);
  if (m >= 1.0) o << m << " m";
  else if (m >= 1e-3) o << m * 1e3 << " mm";
  else o << m * 1e6 << " \u00b5m";
  return o.str();
}

// Scale bar under the cell (the longest 1/2/5 x 10^k m within a fifth of its width, at `top` px)
// and, right of the cell, a swatch per shape entry with its grain count.
void scale_bar_and_legend(std::ostringstream& o, const Assembly& a, const std::vector<LegendEntry>& legend, double s,
                          double width_px, double top) {
  const double margin = 10.0, row = 16.0;
  const std::size_t kMaxLegend = 30;
  const double bar = scale_bar_length(0.2 * a.cell_x), bar_y = top + 12.0;
  o << "<g id=\"scale-bar\"><rect x=\"" << margin << "\" y=\"" << bar_y << "\" width=\"" << bar * s
    << "\" height=\"5\" fill=\"black\"/><text x=\"" << margin + bar * s + 8 << "\" y=\"" << bar_y + 6 << "\">"
    << length_text(bar) << "</text></g>\n";
  const double lx = width_px + 4.0;
  o << "<g id=\"legend\"><text x=\"" << lx << "\" y=\"" << margin + 12 << "\" font-weight=\"bold\">"
    << (a.series == "mixture" ? "shape entries" : "shapes (" + a.series + ")") << "</text>\n";
  for (std::size_t k = 0; k < std::min(legend.size(), kMaxLegend); ++k) {
    const double y = margin + row * static_cast<double>(k + 1);
    o << "<rect x=\"" << lx << "\" y=\"" << y + 2 << "\" width=\"12\" height=\"12\" fill=\"" << kPalette[legend[k].colour]
      << "\" fill-opacity=\"0.75\"/><text x=\"" << lx + 18 << "\" y=\"" << y + 12 << "\">" << legend[k].name << " ("
      << legend[k].grains << (legend[k].grains == 1 ? " grain" : " grains") << ")</text>\n";
  }
  if (legend.size() > kMaxLegend)
    o << "<text x=\"" << lx << "\" y=\"" << margin + row * static_cast<double>(kMaxLegend + 1) + 12 << "\">... "
      << legend.size() - kMaxLegend << " more</text>\n";
  o << "</g>\n";
}

}  // namespace

std::string assembly_svg_text(const Assembly& a, double width_px) {
  const double margin = 10.0;
  const double s = (width_px - 2 * margin) / std::max(a.cell_x, 1e-12);
  std::map<std::string, int> entry_colour;
  std::vector<LegendEntry> legend;
  for (const PlacedGrain& g : a.grains) {
    const GrainType& t = a.types[g.type];
    auto it = std::find_if(legend.begin(), legend.end(), [&](const LegendEntry& e) { return e.name == t.shape; });
    if (it == legend.end()) {
      legend.push_back({t.shape, shape_colour(a, t, entry_colour), 0});
      it = legend.end() - 1;
    }
    ++it->grains;
  }
  if (a.series != "mixture")  // library shapes in their own order (g01, g02, ...)
    std::sort(legend.begin(), legend.end(), [](const LegendEntry& x, const LegendEntry& y) { return x.name < y.name; });
  const std::size_t kMaxLegend = 30;
  const double row = 16.0, legend_w = 190.0, bar_band = 34.0;
  const double cell_h = a.cell_y * s + 2 * margin;
  const double legend_h = margin + row * static_cast<double>(std::min(legend.size(), kMaxLegend) + 2);
  const double h = std::max(cell_h, legend_h) + bar_band;
  std::ostringstream o;
  o.precision(6);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_px + legend_w << "\" height=\"" << h
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<rect x=\"" << margin << "\" y=\"" << margin << "\" width=\"" << a.cell_x * s << "\" height=\"" << a.cell_y * s
    << "\" fill=\"none\" stroke=\"black\" stroke-width=\"1\"" << (a.boundary == "periodic" ? " stroke-dasharray=\"4 3\"" : "")
    << "/>\n";
  // A circular specimen (region = "circle"): its disc, inscribed in the square drawn above.
  if (a.boundary == "circle")
    o << "<circle cx=\"" << margin + 0.5 * a.cell_x * s << "\" cy=\"" << margin + 0.5 * a.cell_y * s << "\" r=\""
      << 0.5 * a.cell_x * s << "\" fill=\"none\" stroke=\"black\" stroke-width=\"1\"/>\n";
  const double oy = margin + a.cell_y * s;
  // A periodic cell's images stop at its edges (not over the legend or the scale bar).
  if (a.boundary == "periodic")
    o << "<clipPath id=\"cell\"><rect x=\"" << margin << "\" y=\"" << margin << "\" width=\"" << a.cell_x * s
      << "\" height=\"" << a.cell_y * s << "\"/></clipPath>\n<g clip-path=\"url(#cell)\">\n";
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    const PlacedGrain& g = a.grains[i];
    const GrainType& t = a.types[g.type];
    const int colour = shape_colour(a, t, entry_colour);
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
  if (a.boundary == "periodic") o << "</g>\n";
  scale_bar_and_legend(o, a, legend, s, width_px, std::max(cell_h, legend_h));
  o << "</svg>\n";
  return o.str();
}

void write_assembly_svg(const Assembly& a, const std::filesystem::path& file, double width_px) {
  write_file_atomic(file, assembly_svg_text(a, width_px));
}

}  // namespace clump2d
