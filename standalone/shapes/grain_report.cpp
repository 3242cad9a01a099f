#include "shapes/grain_report.hpp"

#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "core/output_target.hpp"
#include "shapes/outline.hpp"
#include "shapes/shape_library.hpp"
#include "shapes/shape_metrics.hpp"
#include "shapes/svg_picture.hpp"

namespace clump2d {

double parse_pixel_size_mm(const std::string& text, const std::string& key) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    throw InputError("", key, "'" + text + "' is not a length (a number and a unit: 0.05mm, 50um, 5e-5m)");
  }
  std::string unit = text.substr(used);
  unit.erase(0, unit.find_first_not_of(' '));
  double to_mm = 0.0;
  if (unit.empty() || unit == "mm") to_mm = 1.0;
  else if (unit == "um") to_mm = 1e-3;
  else if (unit == "m") to_mm = 1e3;
  else throw InputError("", key, "'" + text + "': unknown unit '" + unit + "' (m, mm or um)");
  const double mm = value * to_mm;
  // std::stod reads "nan" and "inf": refused here with the rest.
  if (!std::isfinite(mm) || !(mm > 0.0))
    throw InputError("", key, "'" + text + "' is not a positive finite length");
  if (mm < 1e-6 || mm > 100.0)
    throw InputError("", key, "'" + text + "' is outside [1e-6, 100] mm per pixel (1 nm to 0.1 m: a unit mistake?)");
  return mm;
}

std::vector<std::string> grain_report_outputs() { return {"trace.json", "overlay.png", "grains.csv", "outlines.svg"}; }

namespace {
constexpr std::uintmax_t kMaxImageBytes = 256u << 20;  // the tracer's own limit (trace_grains.py)
}  // namespace

void check_trace_request(const std::filesystem::path& image, const std::filesystem::path& out, const std::string& out_key) {
  namespace fs = std::filesystem;
  check_input_file(image, "image", kMaxImageBytes);
  std::error_code ec;
  const fs::file_status out_status = fs::symlink_status(out, ec);
  if (fs::exists(out_status) && !fs::is_directory(out_status)) {
    check_output_target(out, "", out_key);  // a link, device or pipe: named as such
    throw InputError("", out_key, "'" + out.string() + "' exists and is not a directory");
  }
  for (const std::string& f : grain_report_outputs()) check_output_target(out / f, "", out_key);
}

namespace {

constexpr std::uintmax_t kMaxManifestBytes = 16u << 20;

TracedGrain measure_traced(const std::filesystem::path& dir, const nlohmann::json& g, double pixel_mm) {
  TracedGrain t;
  t.id = g.at("id").get<int>();
  t.file = g.at("file").get<std::string>();
  t.area_px = g.at("area_px").get<long>();
  t.centroid_x_mm = g.at("centroid_x_mm").get<double>();
  t.centroid_y_mm = g.at("centroid_y_mm").get<double>();
  const Outline o = read_outline(dir / t.file);  // metres
  const ShapeMetrics m = measure_shape(o.vertices);
  t.area_mm2 = m.area * 1e6;
  t.d_eq_mm = m.equivalent_diameter * 1e3;
  t.d_eq_px = t.d_eq_mm / pixel_mm;
  t.elongation = m.elongation;
  t.roundness = m.roundness;
  t.convexity = m.convexity;
  t.angularity = m.angularity;
  t.corners = m.corners;
  t.powers = powers_class(m.roundness);
  return t;
}

}  // namespace

std::vector<TracedGrain> write_grain_report(const std::filesystem::path& dir) {
  const std::filesystem::path manifest_file = dir / "trace.json";
  for (const char* f : {"grains.csv", "outlines.svg"}) check_output_target(dir / f, "", "--out");
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(read_input_file(manifest_file, "trace manifest", kMaxManifestBytes));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(manifest_file.string(), "", std::string("not a trace manifest: ") + e.what());
  }
  std::vector<TracedGrain> rows;
  std::vector<ShapePanel> panels;
  double pixel_mm = 0.0;
  try {
    pixel_mm = manifest.at("pixel_size_mm").get<double>();
    for (const nlohmann::json& g : manifest.at("grains")) {
      rows.push_back(measure_traced(dir, g, pixel_mm));
      panels.push_back({read_outline(dir / rows.back().file).vertices, {}, "grain " + std::to_string(rows.back().id)});
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(manifest_file.string(), "grains", std::string("not a trace manifest: ") + e.what());
  }
  std::ostringstream csv;
  csv.precision(6);
  csv << "# traced by clump2d shapes from-image from " << manifest.value("image", std::string("?")) << "; pixel "
      << pixel_mm << " mm; threshold " << manifest.value("threshold", 0.0) << " ("
      << manifest.value("threshold_method", std::string("?")) << "), grain phase "
      << manifest.value("grain_phase", std::string("?")) << "; metrics: standalone/shapes/shape_metrics.hpp\n"
      << "grain,file,area_px,area_mm2,d_eq_mm,d_eq_px,elongation,roundness,convexity,powers_class,corners,angularity,"
         "centroid_x_mm,centroid_y_mm\n";
  for (const TracedGrain& t : rows)
    csv << t.id << "," << t.file << "," << t.area_px << "," << t.area_mm2 << "," << t.d_eq_mm << "," << t.d_eq_px << ","
        << t.elongation << "," << t.roundness << "," << t.convexity << "," << t.powers << "," << t.corners << ","
        << t.angularity << "," << t.centroid_x_mm << "," << t.centroid_y_mm << "\n";
  write_file_atomic(dir / "grains.csv", csv.str());
  write_shapes_svg(panels, 8, dir / "outlines.svg");
  return rows;
}

}  // namespace clump2d
