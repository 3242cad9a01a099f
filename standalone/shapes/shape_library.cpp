#include "shapes/shape_library.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "shapes/shape_metrics.hpp"

namespace clump2d {

double series_rounding_fraction(const std::string& series) {
  if (series == "high") return 0.0;
  if (series == "medium") return 0.10;
  if (series == "round") return 0.22;
  throw std::invalid_argument("unknown series '" + series + "' (high, medium, round)");
}

Rng::Rng(std::uint64_t seed) {
  // Standard mt19937_64 seeding (state_[i] = f * (s[i-1] ^ (s[i-1] >> 62)) + i).
  state_[0] = seed;
  for (int i = 1; i < 312; ++i)
    state_[i] = 6364136223846793005ULL * (state_[i - 1] ^ (state_[i - 1] >> 62)) + static_cast<std::uint64_t>(i);
  index_ = 312;
}

std::uint64_t Rng::next() {
  if (index_ >= 312) {
    for (int i = 0; i < 312; ++i) {
      std::uint64_t x = (state_[i] & 0xFFFFFFFF80000000ULL) | (state_[(i + 1) % 312] & 0x7FFFFFFFULL);
      std::uint64_t xa = x >> 1;
      if (x & 1ULL) xa ^= 0xB5026F5AA96619E9ULL;
      state_[i] = state_[(i + 156) % 312] ^ xa;
    }
    index_ = 0;
  }
  std::uint64_t y = state_[index_++];
  y ^= (y >> 29) & 0x5555555555555555ULL;
  y ^= (y << 17) & 0x71D67FFFEDA60000ULL;
  y ^= (y << 37) & 0xFFF7EEE000000000ULL;
  y ^= y >> 43;
  return y;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
double Rng::uniform(double a, double b) { return a + (b - a) * uniform(); }

std::string library_name(int index) {
  // Appending piecewise: GCC 12 gives a false -Wrestrict on "g" + std::string temporaries.
  std::string out = "g";
  if (index + 1 < 10) out += '0';
  out += std::to_string(index + 1);
  return out;
}

std::string library_file(int index, const std::string& series) { return library_name(index) + "_" + series + ".csv"; }

OutlineGenerator generator_preset(const std::string& name) {
  OutlineGenerator g;
  if (name == "default") return g;
  if (name == "sharp") {
    // Fewer, sharper corners and a concavity: 4-6 vertices, convex corners down to 45 degrees,
    // vertices from 0.35 to 1 of the radius, convexity 0.80-0.95 (every grain has a re-entrant
    // corner), elongation as the default library.
    g.min_vertices = 4;
    g.max_vertices = 6;
    g.min_corner_angle_deg = 50.0;
    g.min_radius = 0.5;
    g.notch_depth = 0.06;
    g.name = "sharp";
    return g;
  }
  throw std::invalid_argument("unknown outline generator preset '" + name + "' (default, sharp)");
}

std::string powers_class(double r) {
  if (r < 0.17) return "very angular";
  if (r < 0.25) return "angular";
  if (r < 0.35) return "sub-angular";
  if (r < 0.49) return "sub-rounded";
  if (r < 0.70) return "rounded";
  return "well rounded";
}

Outline make_high_angular(std::uint64_t seed, int index, const OutlineGenerator& gen) {
  Rng rng(seed * 1000003ULL + static_cast<std::uint64_t>(index));
  const double pi = std::numbers::pi;
  const double eq_radius = 5e-3 * std::pow(4.0, index / 15.0);
  const int span = gen.max_vertices - gen.min_vertices + 1;
  for (int attempt = 0; attempt < 1000000; ++attempt) {
    int n = gen.min_vertices + static_cast<int>(rng.uniform() * span);
    double phase = rng.uniform(0, 2 * pi);
    std::vector<Point> v;
    for (int i = 0; i < n; ++i) {
      double a = phase + (i + rng.uniform(-0.35, 0.35)) * 2 * pi / n;
      double r = rng.uniform(gen.min_radius, gen.max_radius);
      v.push_back({r * std::cos(a), r * std::sin(a)});
    }
    double area = signed_area(v);
    if (area <= 0) continue;
    double deq = equivalent_diameter(area);
    bool ok = true;
    for (int i = 0; i < n && ok; ++i) {
      const Point& a = v[(i + n - 1) % n];
      const Point& b = v[i];
      const Point& c = v[(i + 1) % n];
      if (std::hypot(c.x - b.x, c.y - b.y) < 0.10 * deq) ok = false;
      double turn = std::atan2((b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x),
                               (b.x - a.x) * (c.x - b.x) + (b.y - a.y) * (c.y - b.y));
      double interior = pi - turn;  // < pi at a convex vertex
      if (interior < gen.min_corner_angle_deg * pi / 180.0) ok = false;
    }
    if (!ok) continue;
    Outline out{v};
    try {
      validate_outline(out, "generated");
    } catch (const std::exception&) {
      continue;
    }
    if (feret_elongation(out.vertices) > gen.max_elongation) continue;
    const double convexity = area / signed_area(convex_hull(out.vertices));
    if (convexity < gen.min_convexity || convexity > gen.max_convexity + 1e-12) continue;
    Point c = centroid(out.vertices);
    double s = eq_radius / (0.5 * deq);
    out.vertices = transformed(out.vertices, s, 0.0, {-c.x * s, -c.y * s});
    // Like the paper's selection, keep only outlines whose rounded versions keep the elongation.
    bool keeps = true;
    double e0 = feret_elongation(out.vertices);
    for (const std::string& series : {std::string("medium"), std::string("round")}) {
      try {
        if (std::abs(feret_elongation(make_series(out, series).vertices) - e0) > 0.03) keeps = false;
      } catch (const std::exception&) {
        keeps = false;  // Boost's buffer occasionally returns a self-touching ring; skip that outline
      }
    }
    if (!keeps) continue;
    if (gen.notch_depth > 0) {
      // Concavity: each side's midpoint moves inward along the side's normal (counter-clockwise
      // ring: inward normal of (dx, dy) is (-dy, dx)), then the area is restored about the centroid.
      const double deq_now = equivalent_diameter(signed_area(out.vertices));
      std::vector<Point> notched;
      for (std::size_t i = 0, m = out.vertices.size(); i < m; ++i) {
        const Point& a = out.vertices[i];
        const Point& b = out.vertices[(i + 1) % m];
        double dx = b.x - a.x, dy = b.y - a.y, l = std::hypot(dx, dy);
        notched.push_back(a);
        notched.push_back({0.5 * (a.x + b.x) - gen.notch_depth * deq_now * dy / l,
                           0.5 * (a.y + b.y) + gen.notch_depth * deq_now * dx / l});
      }
      Outline notched_outline{notched};
      try {
        validate_outline(notched_outline, "generated notched");
      } catch (const std::exception&) {
        continue;
      }
      const double s2 = std::sqrt(signed_area(out.vertices) / signed_area(notched_outline.vertices));
      const Point cn = centroid(notched_outline.vertices);
      notched_outline.vertices = transformed(notched_outline.vertices, s2, 0.0, {-cn.x * s2, -cn.y * s2});
      bool keeps_notched = true;
      for (const std::string& series : {std::string("medium"), std::string("round")}) {
        try {
          make_series(notched_outline, series);
        } catch (const std::exception&) {
          keeps_notched = false;
        }
      }
      if (!keeps_notched) continue;
      out = notched_outline;
    }
    return out;
  }
  throw std::runtime_error("make_high_angular: no acceptable outline found");
}

Outline make_series(const Outline& high, const std::string& series) {
  double f = series_rounding_fraction(series);
  if (f == 0.0) return high;
  double area = signed_area(high.vertices);
  double deq = equivalent_diameter(area);
  std::vector<Point> r = round_corners(high.vertices, f * deq);
  if (r.size() < 3) throw std::runtime_error("make_series: rounding removed the outline");
  // Rescale to the original area about the new centroid, then centre on the origin.
  double s = std::sqrt(area / signed_area(r));
  Point c = centroid(r);
  Outline out{transformed(r, s, 0.0, {-c.x * s, -c.y * s})};
  validate_outline(out, "generated " + series);
  return out;
}

int write_library(const std::filesystem::path& dir, std::uint64_t seed, const OutlineGenerator& gen) {
  std::filesystem::create_directories(dir);
  std::ostringstream table;
  table.precision(6);
  table << "shape,series,file,vertices,area_mm2,equivalent_diameter_mm,elongation,convexity,roundness,corners,"
           "angularity,inscribed_radius_mm,rect_elongation\n";
  int files = 0;
  double sum_round[3] = {0, 0, 0}, sum_ang[3] = {0, 0, 0}, sum_conv[3] = {0, 0, 0}, sum_corners[3] = {0, 0, 0};
  double min_angle = 180.0;
  const std::string generate_command =
      "clump2d shapes generate --seed " + std::to_string(seed) + (gen.name == "default" ? "" : " --preset " + gen.name);
  for (int i = 0; i < kLibraryTypes; ++i) {
    Outline high = make_high_angular(seed, i, gen);
    for (std::size_t v = 0, n = high.vertices.size(); v < n; ++v) {
      const Point& a = high.vertices[(v + n - 1) % n];
      const Point& b = high.vertices[v];
      const Point& c = high.vertices[(v + 1) % n];
      double turn = std::atan2((b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x),
                               (b.x - a.x) * (c.x - b.x) + (b.y - a.y) * (c.y - b.y));
      if (turn > 0) min_angle = std::min(min_angle, 180.0 - turn * 180.0 / std::numbers::pi);
    }
    for (std::size_t si = 0; si < kSeries.size(); ++si) {
      const std::string& series = kSeries[si];
      Outline o = make_series(high, series);
      std::ostringstream comment;
      comment << library_name(i) << " " << series << "-angular grain outline, mm, counter-clockwise, centred on its area centroid.\n"
              << "Generated by `" << generate_command << "` (standalone/shapes/shape_library.cpp);"
              << " rounding radius " << series_rounding_fraction(series) << " x d_eq.";
      write_outline_csv(o, dir / library_file(i, series), comment.str());
      ++files;
      ShapeMetrics m = measure_shape(o.vertices);
      table << library_name(i) << "," << series << "," << library_file(i, series) << "," << o.vertices.size() << ","
            << m.area * 1e6 << "," << m.equivalent_diameter * 1e3 << "," << m.elongation << "," << m.convexity << ","
            << m.roundness << "," << m.corners << "," << m.angularity << "," << m.inscribed_radius * 1e3 << "," << m.rect_elongation << "\n";
      sum_round[si] += m.roundness / kLibraryTypes;
      sum_ang[si] += m.angularity / kLibraryTypes;
      sum_conv[si] += m.convexity / kLibraryTypes;
      sum_corners[si] += static_cast<double>(m.corners) / kLibraryTypes;
    }
  }
  write_file_atomic(dir / "metrics.csv", table.str());
  std::ostringstream readme;
  readme.precision(3);
  readme << "# Grain outline library" << (gen.name == "default" ? "" : " (preset \"" + gen.name + "\")") << "\n\n"
         << "16 high-angular outlines (`gNN_high.csv`) and their medium-angular (`gNN_medium.csv`) and round\n"
         << "(`gNN_round.csv`) versions, in millimetres, counter-clockwise, centred on the area centroid.\n"
         << "Equivalent radius 5 mm x 4^(k/15), k = 0..15 (5-20 mm); Feret elongation <= " << gen.max_elongation
         << ", changing by <= 0.03 across the series;\n"
         << gen.min_vertices << "-" << gen.max_vertices << " vertices at " << gen.min_radius << "-" << gen.max_radius
         << " of the radius, convex corners >= " << gen.min_corner_angle_deg << " degrees (sharpest drawn: " << min_angle
         << "), convexity " << gen.min_convexity << "-" << gen.max_convexity << ".\n\n"
         << "Medium and round versions: morphological opening then closing of the high-angular outline with a\n"
         << "disc of radius 0.10 x d_eq (medium) and 0.22 x d_eq (round), rescaled to the high-angular area.\n\n"
         << "`metrics.csv` lists area, equivalent diameter, elongation, convexity, Wadell roundness, corners\n"
         << "and angularity of every outline. Means over the 16 grains, with the Powers (1953) roundness class\n"
         << "of the mean roundness (very angular < 0.17 < angular < 0.25 < sub-angular < 0.35 < sub-rounded\n"
         << "< 0.49 < rounded < 0.70 < well rounded):\n\n"
         << "| series | Wadell roundness | Powers class | angularity (bending energy, circle = 1) | convexity | corners |\n"
         << "|---|---|---|---|---|---|\n";
  for (std::size_t si = 0; si < kSeries.size(); ++si)
    readme << "| " << kSeries[si] << " | " << sum_round[si] << " | " << powers_class(sum_round[si]) << " | " << sum_ang[si]
           << " | " << sum_conv[si] << " | " << sum_corners[si] << " |\n";
  readme << "\nRegenerate (byte-identical for the same seed):\n\n"
         << "    " << generate_command << " --out " << (gen.name == "default" ? "cases/shapes" : "cases/shapes_" + gen.name) << "\n";
  write_file_atomic(dir / "README.md", readme.str());
  return files;
}

}  // namespace clump2d
