// SVG pictures of outlines with their circles (the seed paper's Figures 2 and 4) and of whole
// assemblies (Figure 6). Plain SVG 1.1 text, no dependency; y axis flipped so +y points up.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geometry/disc_union.hpp"
#include "shapes/assembly.hpp"
#include "shapes/outline.hpp"

namespace clump2d {

// One panel: an outline (may be empty), its circles (may be empty) and a caption.
struct ShapePanel {
  std::vector<Point> outline;
  std::vector<Circle> circles;
  std::string caption;
};

// Panels in a grid of `columns`, each scaled to the same pixels per metre (true relative size).
void write_shapes_svg(const std::vector<ShapePanel>& panels, int columns, const std::filesystem::path& file);

// The whole assembly: cell outline, every grain's circles (filled, colour by type shape), a
// scale bar, and a legend with a swatch per shape entry (mixture) or library shape and its grain
// count. The text of the SVG, and the same written to `file` (atomically).
std::string assembly_svg_text(const Assembly& a, double width_px = 900.0);
void write_assembly_svg(const Assembly& a, const std::filesystem::path& file, double width_px = 900.0);

}  // namespace clump2d
