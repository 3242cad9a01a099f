#include "cli/from_image_command.hpp"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "cli/cli_errors.hpp"
#include "cli/python_script.hpp"
#include "core/input_error.hpp"
#include "shapes/grain_report.hpp"

namespace clump2d {
namespace {

struct FromImageArgs {
  std::string image;
  std::string pixel_size;
  std::string out;
  std::string threshold = "otsu";
  std::string grain = "auto";
  double split_depth = 0.5;
  int min_area_px = 30;
  std::string python = "/usr/bin/python3.11";
};

// Everything refused before the tracer starts, so that bad input writes nothing (exit 2).
std::vector<std::string> checked_script_args(const FromImageArgs& a) {
  const double pixel_mm = parse_pixel_size_mm(a.pixel_size, "--pixel-size");
  check_trace_request(a.image, a.out, "--out");
  if (!std::filesystem::exists(a.python))
    throw InputError("", "--python", a.python + ": no such interpreter (Debian python3.11 with python3-opencv and "
                                                "python3-skimage; scripts/setup.sh installs them)");
  std::vector<std::string> args = {a.image, "--out", a.out, "--pixel-size-mm", std::to_string(pixel_mm),
                                   "--grain", a.grain, "--split-depth", std::to_string(a.split_depth),
                                   "--min-area-px", std::to_string(a.min_area_px)};
  if (a.threshold != "otsu") {
    std::size_t used = 0;
    double t = 0.0;
    try {
      t = std::stod(a.threshold, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != a.threshold.size() || !std::isfinite(t))
      throw InputError("", "--threshold", "'" + a.threshold + "' is neither otsu nor a finite grey level");
    args.insert(args.end(), {"--threshold", a.threshold});
  }
  // std::to_string keeps 6 decimals: the tracer gets the pixel size to full precision instead.
  std::ostringstream px;
  px.precision(17);
  px << pixel_mm;
  args[4] = px.str();
  return args;
}

void print_report(const std::vector<TracedGrain>& rows, const std::string& out) {
  std::map<std::string, int> classes;
  double roundness = 0.0, d_eq = 0.0;
  for (const TracedGrain& t : rows) {
    ++classes[t.powers];
    roundness += t.roundness;
    d_eq += t.d_eq_mm;
  }
  const double n = static_cast<double>(rows.size());
  std::cout << rows.size() << " grains measured: mean d_eq " << d_eq / n << " mm, mean Wadell roundness "
            << roundness / n << "; Powers classes:";
  for (const auto& [name, count] : classes) std::cout << " " << name << " " << count << ";";
  std::cout << "\nwritten to " << out << ": one outline CSV (x_mm,y_mm) per grain, grains.csv (report), trace.json, "
            << "overlay.png (outlines over the image), outlines.svg\n";
}

}  // namespace

void register_from_image_command(CLI::App& shapes) {
  auto args = std::make_shared<FromImageArgs>();
  CLI::App* fi = shapes.add_subcommand(
      "from-image", "grain outlines from a binary or grey image: threshold, watershed split of touching grains, "
                    "traced outlines (mm), per-grain report, overlay picture");
  fi->add_option("image", args->image, "image file (PNG, TIFF, JPEG, BMP, PGM; grey or colour, 8 or 16 bit)")->required();
  fi->add_option("--pixel-size", args->pixel_size, "length of one pixel with its unit: 0.05mm, 50um, 5e-5m")->required();
  fi->add_option("--out", args->out, "directory for the outlines and the report")->required();
  fi->add_option("--threshold", args->threshold, "otsu (Otsu's threshold of the grey levels) or a grey level")
      ->capture_default_str();
  fi->add_option("--grain", args->grain, "grain phase: dark, bright, or auto (the phase on less of the image border)")
      ->check(CLI::IsMember({"auto", "dark", "bright"}))
      ->capture_default_str();
  fi->add_option("--split-depth", args->split_depth,
                 "watershed: split a blob at a saddle deeper than this x its largest inscribed radius")
      ->check(CLI::Range(0.01, 0.99))
      ->capture_default_str();
  fi->add_option("--min-area-px", args->min_area_px, "grains smaller than this (pixels) are left out")
      ->check(CLI::Range(3, 100000000))
      ->capture_default_str();
  fi->add_option("--python", args->python, "interpreter with OpenCV and scikit-image")->capture_default_str();
  fi->callback([args] {
    std::vector<std::string> script_args;
    guarded([&] { script_args = checked_script_args(*args); });
    run_python_script(args->python, repository_script("image/trace_grains.py", "CLUMP2D_TRACE_SCRIPT"), script_args);
    guarded([&] { print_report(write_grain_report(args->out), args->out); });
  });
}

}  // namespace clump2d
