// clump2d.shapes_from_image: `clump2d shapes from-image` from Python. The tracer
// (validation/image/trace_grains.py, OpenCV and scikit-image) runs in this interpreter, then the
// library measures the traced outlines (shapes/grain_report.hpp), as the CLI does; the same checks
// refuse bad input first (clump2d.InputError, nothing written).
#include "image_binding.hpp"

#include <pybind11/stl.h>

#include <filesystem>
#include <string>

#include "core/data_dir.hpp"
#include "core/input_error.hpp"
#include "shapes/grain_report.hpp"

namespace py = pybind11;

namespace clump2d::py_module {
namespace {

// The trace_grains.py functions, loaded from the data directory (as the CLI finds its scripts).
py::dict tracer_module() {
  const std::filesystem::path script = data_path("validation/image/trace_grains.py");
  if (script.empty() || !std::filesystem::exists(script))
    throw InputError("", "shapes_from_image", "validation/image/trace_grains.py not found (data directory: " + data_dir_text() + ")");
  return py::module_::import("runpy").attr("run_path")(script.string(), py::arg("run_name") = "clump2d_trace_grains");
}

py::dict shapes_from_image(const std::string& image, const std::string& pixel_size, const std::string& out,
                           py::object threshold, const std::string& grain, double split_depth, int min_area_px) {
  const double pixel_mm = parse_pixel_size_mm(pixel_size, "pixel_size");
  check_trace_request(image, out, "out");
  py::dict tracer = tracer_module();
  py::dict manifest;
  try {
    manifest = tracer["trace"](image, out, pixel_mm, threshold, grain, split_depth, min_area_px);
  } catch (py::error_already_set& e) {
    if (!e.matches(tracer["TraceError"])) throw;
    py::object err = e.value();
    throw InputError(py::str(err.attr("file")), py::str(err.attr("key")), py::str(err.attr("reason")));
  }
  py::list rows;
  for (const TracedGrain& t : write_grain_report(out)) {
    py::dict r;
    r["grain"] = t.id;
    r["file"] = (std::filesystem::path(out) / t.file).string();
    r["area_px"] = t.area_px;
    r["area_mm2"] = t.area_mm2;
    r["d_eq_mm"] = t.d_eq_mm;
    r["d_eq_px"] = t.d_eq_px;
    r["elongation"] = t.elongation;
    r["roundness"] = t.roundness;
    r["convexity"] = t.convexity;
    r["powers_class"] = t.powers;
    r["corners"] = t.corners;
    r["angularity"] = t.angularity;
    r["centroid_x_mm"] = t.centroid_x_mm;
    r["centroid_y_mm"] = t.centroid_y_mm;
    rows.append(r);
  }
  manifest["grains"] = rows;
  return manifest;
}

}  // namespace

void register_image_functions(py::module_& m) {
  m.def("shapes_from_image", &shapes_from_image, py::arg("image"), py::arg("pixel_size"), py::arg("out"),
        py::arg("threshold") = py::none(), py::arg("grain") = "auto", py::arg("split_depth") = 0.5,
        py::arg("min_area_px") = 30,
        "Grain outlines traced from an image, as `clump2d shapes from-image` (docs/image.md): pixel_size with "
        "its unit ('0.05mm', '50um'); threshold None = Otsu's, or a grey level; grain 'auto', 'dark' or 'bright'. "
        "Writes into out one outline CSV (x_mm,y_mm) per grain, grains.csv, trace.json, overlay.png, outlines.svg; "
        "returns trace.json's dict with 'grains' replaced by the measured rows (area_mm2, d_eq_mm, elongation, "
        "roundness, convexity, powers_class, ...). Bad input raises clump2d.InputError before anything is written.");
}

}  // namespace clump2d::py_module
