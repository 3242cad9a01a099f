// Grains traced from an image (`clump2d shapes from-image`, `clump2d.shapes_from_image`): the pixel
// size option, the Powers roundness class, and the per-grain report of the traced outlines, measured
// by the library's own shape metrics (shape_metrics.hpp), so the numbers are those of
// `clump2d shapes measure` on the same files. The tracing itself is validation/image/trace_grains.py
// (OpenCV, scikit-image); it leaves OUT/trace.json and one outline CSV (x_mm,y_mm) per grain.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace clump2d {

// "0.05mm", "50 um", "5e-5m", "0.05" (mm): the pixel size in mm. Refused (InputError naming
// `key`): no number, an unknown unit, not finite, <= 0, or outside [1e-6, 100] mm (1 nm to 0.1 m
// per pixel: beyond that a grain is below a nanometre or above metres, a unit mistake).
double parse_pixel_size_mm(const std::string& text, const std::string& key);

struct TracedGrain {
  int id = 0;
  std::string file;  // outline file name inside the trace directory
  long area_px = 0;
  double area_mm2 = 0, d_eq_mm = 0, d_eq_px = 0, elongation = 1, roundness = 1, convexity = 1, angularity = 1;
  double centroid_x_mm = 0, centroid_y_mm = 0;
  int corners = 0;
  std::string powers;  // Powers (1953) class of the roundness (shape_library.hpp powers_class)
};

// Reads dir/trace.json and every outline it lists, measures them, and writes dir/grains.csv (one
// row per grain, units in the column names) and dir/outlines.svg, atomically; returns the rows.
// The outputs are checked first (check_output_target); InputError on a manifest or outline that
// does not read.
std::vector<TracedGrain> write_grain_report(const std::filesystem::path& dir);

// The names write_grain_report and the tracer write inside the trace directory (for up-front checks).
std::vector<std::string> grain_report_outputs();

// What is refused before the tracer starts, so that bad input writes nothing (InputError): an
// image that is not a regular file (a FIFO would block the read) or is over 256 MB, and an `out`
// that exists and is not a directory, or holds one of grain_report_outputs() that is not a
// regular file (a link, device or pipe). `out_key` names the option or argument.
void check_trace_request(const std::filesystem::path& image, const std::filesystem::path& out, const std::string& out_key);

}  // namespace clump2d
