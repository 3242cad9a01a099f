#include "svg_png.hpp"

#include <unistd.h>

#include <system_error>

#include "core/input_error.hpp"
#include "core/output_target.hpp"
#include "core/state_io.hpp"
#include "python_script.hpp"

namespace fs = std::filesystem;

namespace clump2d {

void write_png_from_svg(const std::string& svg_text, const fs::path& png, double dpi, const std::string& option) {
  const char* const kTool = "/usr/bin/rsvg-convert";
  std::error_code ec;
  if (!fs::exists(kTool, ec))
    throw OutputError(std::string("cannot write ") + png.string() + " (" + option + "): " + kTool +
                      " not found (Debian 12: apt-get install librsvg2-bin)");
  const std::string tag = ".tmp." + std::to_string(::getpid());
  const fs::path svg_tmp = png.string() + tag + ".svg", png_tmp = png.string() + tag + ".png";
  write_file_atomic(svg_tmp, svg_text);
  // 96 px per inch is the SVG's own unit: a zoom of dpi / 96 keeps the picture's proportions.
  const int code = run_program({kTool, "--format", "png", "--zoom", std::to_string(dpi / 96.0), "--background-color",
                                "white", "--output", png_tmp.string(), svg_tmp.string()});
  fs::remove(svg_tmp, ec);
  if (code != 0) {
    fs::remove(png_tmp, ec);
    throw OutputError(std::string("cannot write ") + png.string() + " (" + option + "): rsvg-convert exited " +
                      std::to_string(code));
  }
  // Again just before the rename: a node that appeared since the up-front check (exit 5).
  if (const std::string why = output_target_refusal(png); !why.empty()) {
    fs::remove(png_tmp, ec);
    throw OutputError("refused to write " + png.string() + " (" + option + "): " + why);
  }
  fs::rename(png_tmp, png, ec);
  if (ec) {
    fs::remove(png_tmp, ec);
    throw OutputError("cannot write " + png.string() + ": " + ec.message());
  }
}

}  // namespace clump2d
