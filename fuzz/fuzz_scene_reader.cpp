// libFuzzer target for the two text readers a user feeds clump2d: the TOML scene reader
// (read_scene_text: syntax, sections, engines, keys, values, grains, overlap check) and the outline
// reader (parse_vertex_list / parse_svg_path + validate_outline). The first byte picks the reader,
// the rest is the text. Every bad input must end in InputError (or, for an engine's own setup,
// std::exception) -- never a crash, a hang, a sanitizer report or another exception type.
// Build: cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCLUMP2D_FUZZ=ON
//        -DCLUMP2D_BUILD_TESTS=OFF -DCLUMP2D_BUILD_PYTHON=OFF -DCLUMP2D_BUILD_BENCH=OFF
//        && cmake --build build-fuzz --target fuzz_scene_reader
// Run:   build-fuzz/bin/fuzz_scene_reader fuzz/corpus cases/tests/bad -max_total_time=60
// An [assembly] would generate grains (seconds each) or read files: the target skips inputs that
// contain the word, so the fuzzer spends its time on the reader itself.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/input_error.hpp"
#include "run/scene_reader.hpp"
#include "shapes/outline.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > 1 << 16) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0: {
        if (text.find("assembly") != std::string::npos) return 0;
        clump2d::LoadedScene s = clump2d::read_scene_text(text, "<fuzz>", "/nonexistent");
        break;
      }
      case 1: {
        double unit = 1.0;
        clump2d::Outline o = clump2d::parse_vertex_list(text, "<fuzz>", unit);
        clump2d::validate_outline(o, "<fuzz>");
        break;
      }
      default: {
        clump2d::Outline o = clump2d::parse_svg_path(text, "<fuzz>");
        clump2d::validate_outline(o, "<fuzz>");
        break;
      }
    }
  } catch (const clump2d::InputError&) {
  }
  return 0;
}
