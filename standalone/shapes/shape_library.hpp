// The library of grain outlines: 16 seeded high-angular outlines and their medium-angular and
// round versions (same outline with corners rounded, rescaled to the same area), after the
// seed paper's section 3 (16 types, equivalent radius 5-20 mm, elongation ~1).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "shapes/outline.hpp"

namespace clump2d {

inline constexpr int kLibraryTypes = 16;
inline constexpr std::uint64_t kLibrarySeed = 20240611;
inline const std::vector<std::string> kSeries = {"high", "medium", "round"};

// Corner-rounding radius of each series as a fraction of the grain's equivalent diameter.
double series_rounding_fraction(const std::string& series);

// Deterministic uniform [0,1) from a 64-bit Mersenne Twister: std::mt19937_64 is specified by
// the standard, the std:: distributions are not, so outlines are identical on every toolchain.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  double uniform();                    // [0, 1)
  double uniform(double a, double b);  // [a, b)
  std::uint64_t next();

 private:
  std::uint64_t state_[312];
  int index_;
};

// High-angular outline number index (0-based) of the library for this seed, in metres, centred
// on its area centroid: a random star-shaped polygon of 5-9 sharp vertices (a Voronoi-cell-like
// crushed-rock outline) accepted only if elongation <= max_elongation, every convex corner has an
// interior angle >= 70 degrees (sharper spikes would need circles below any sensible minimum
// radius), and no edge is shorter than 10 % of the equivalent diameter. Equivalent radius:
// 5 mm * 4^(index/15), i.e. 5 to 20 mm in geometric steps.
Outline make_high_angular(std::uint64_t seed, int index, double max_elongation = 1.12);

// The series version of a high-angular outline: corners rounded by opening+closing with radius
// series_rounding_fraction * d_eq, then rescaled about the centroid to the original area.
Outline make_series(const Outline& high, const std::string& series);

std::string library_name(int index);  // "g01" ... "g16"
std::string library_file(int index, const std::string& series);  // "g01_high.csv"

// Writes the 48 outline files, metrics.csv (outline metrics per grain and series) and
// README.md into dir. Returns the number of files written.
int write_library(const std::filesystem::path& dir, std::uint64_t seed);

}  // namespace clump2d
