// `clump2d shapes from-image IMAGE --pixel-size 0.05mm --out DIR`: grain outlines traced from an
// image (validation/image/trace_grains.py under Debian's python3.11, OpenCV and scikit-image), then
// measured by the library (shapes/grain_report.hpp).
#pragma once

#include <CLI/CLI.hpp>

namespace clump2d {

void register_from_image_command(CLI::App& shapes);

}  // namespace clump2d
