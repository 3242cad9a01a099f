// PNG pictures from the SVG ones (the assembly picture's --png): rasterised by librsvg's
// rsvg-convert (Debian librsvg2-bin), so that the PNG is the SVG pixel for pixel, at `dpi`.
#pragma once

#include <filesystem>
#include <string>

namespace clump2d {

// Writes `svg_text` as a PNG to `png` (through a temporary file and a rename; the target is
// checked as every output is, naming `option`). OutputError when rsvg-convert is missing or fails.
void write_png_from_svg(const std::string& svg_text, const std::filesystem::path& png, double dpi, const std::string& option);

}  // namespace clump2d
