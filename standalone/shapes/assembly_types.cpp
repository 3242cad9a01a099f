// Grain types: shapes decomposed once at unit size, scaled per drawn size (assembly_types.hpp).
#include "shapes/assembly_types.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/input_file.hpp"

namespace clump2d {

BaseShape make_library_base(const Context& ctx, const Options& o, const std::string& shape, const std::string& series,
                            double& budget_left) {
  BaseShape b;
  b.key = shape;
  b.type_prefix = shape + "_" + series;
  b.shape = shape;
  b.series = series;
  b.disc = series == "disc";
  b.decomposition = o.decomposition;
  std::string file_series = series == "disc" ? "high" : series;
  std::string name = shape + "_" + file_series + ".csv";
  std::filesystem::path path = o.shapes_dir / name;
  if (std::error_code ec; !std::filesystem::exists(path, ec))
    throw ctx.error("shapes", "outline '" + path.string() + "' for shape '" + shape + "' does not exist");
  check_input_file(path, "outline file", kMaxOutlineBytes, ctx.file, "assembly.shapes");
  Outline outline = read_outline(path);
  b.outline_file = series == "disc" ? "" : (std::filesystem::path(o.shapes_dir_text) / name).string();
  try {
    decompose_base(b, outline.vertices, budget_left, ctx, "fidelity", path.string());
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& err) {
    // The outline's fault (a needle thinner than min_radius, a circle budget below its corners): named, exit 2.
    throw ctx.error("shapes", "outline '" + path.string() + "' cannot be decomposed: " + err.what());
  }
  return b;
}

void make_disc_base(BaseShape& b) {
  b.disc = true;
  b.circles = {{0.0, 0.0, 0.5}};
  b.report.circles = 1;
  b.report.area_ratio = 1.0;
  b.report.min_radius = b.report.max_radius = 0.5;
  b.report.tolerance_met = true;
  std::vector<Point> ring;
  for (int k = 0; k < 64; ++k)
    ring.push_back({0.5 * std::cos(2 * std::numbers::pi * k / 64), 0.5 * std::sin(2 * std::numbers::pi * k / 64)});
  b.outline = ring;
  b.unit_area = disc_union_properties(b.circles).area;
}

void decompose_base(BaseShape& b, const std::vector<Point>& vertices_m, double& budget_left, const Context& ctx,
                    const std::string& key, const std::string& file) {
  double area = signed_area(vertices_m);
  b.deq = equivalent_diameter(area);
  Point c = centroid(vertices_m);
  std::vector<Point> unit = transformed(vertices_m, 1.0 / b.deq, 0.0, {-c.x / b.deq, -c.y / b.deq});
  if (b.disc) {
    make_disc_base(b);
    return;
  }
  DecompositionOptions opt = b.decomposition;
  const bool assembly_limit = budget_left < opt.work_budget;
  opt.work_budget = std::max(0.0, std::min(opt.work_budget, budget_left));
  Decomposition d;
  try {
    d = decompose_outline(unit, opt);
  } catch (const DecompositionCostError& e) {
    std::ostringstream why;
    why << "'" << file << "': " << e.what();
    if (assembly_limit)
      why << " (what is left of the assembly's budget of " << kAssemblyDecompositionWorkBudget
          << " evaluations for all its outlines; fewer or cheaper entries)";
    throw ctx.error(key, why.str());
  }
  budget_left -= d.report.work;
  UnionProperties props = disc_union_properties(d.circles);
  for (Circle& ci : d.circles) {
    ci.x -= props.centroid_x;
    ci.y -= props.centroid_y;
  }
  b.circles = d.circles;
  b.report = d.report;
  b.outline = transformed(unit, 1.0, 0.0, {-props.centroid_x, -props.centroid_y});
  b.unit_area = props.area;
}

GrainType scaled_type(const BaseShape& b, double deq) {
  GrainType t;
  t.shape = b.shape;
  t.series = b.series;
  t.outline_file = b.outline_file;
  t.units = b.units;
  t.decomposition = b.disc ? "" : b.decomposition.method;
  t.descriptor_tolerance = b.disc ? 0.0 : b.decomposition.descriptor_tolerance;
  t.fidelity = b.disc ? 0.0 : b.decomposition.tolerance;
  t.min_radius = b.disc ? 0.0 : b.decomposition.min_radius;
  t.max_circles = b.disc ? 0 : b.decomposition.max_circles;
  // A mixture disc has no size of its own: its scale is its diameter in metres (scale x 1 m).
  t.scale = b.deq > 0 ? deq / b.deq : deq;
  t.equivalent_diameter = deq;
  for (Circle c : b.circles) {
    c.x *= deq;
    c.y *= deq;
    c.r *= deq;
    t.circles.push_back(c);
    t.bounding_radius = std::max(t.bounding_radius, std::hypot(c.x, c.y) + c.r);
  }
  t.outline = transformed(b.outline, deq, 0.0, {0, 0});
  t.area = disc_union_properties(t.circles).area;
  t.report = b.report;
  std::ostringstream name;
  name << b.type_prefix;
  // The greedy cover keeps its original names ("_f<fidelity>"); the corners method says so ("_c").
  if (!b.disc) name << (b.decomposition.method == "corners" ? "_c" : "_f") << b.decomposition.tolerance;
  name.precision(4);
  name << "_d" << deq * 1e3 << "mm";
  t.name = name.str();
  return t;
}

double TypeCache::snapped(double deq) const {
  if (size_step_ <= 0) return deq;
  const double ref = 0.01, q = std::log1p(size_step_);
  return ref * std::exp(q * std::round(std::log(deq / ref) / q));
}

int TypeCache::get(Assembly& a, const BaseShape& b, double deq_or_zero, double scale_or_zero) {
  double deq = deq_or_zero > 0 ? snapped(deq_or_zero) : scale_or_zero * b.deq;
  auto key = std::make_pair(b.key, deq);
  auto it = index_.find(key);
  if (it != index_.end()) return it->second;
  a.types.push_back(scaled_type(b, deq));
  int id = static_cast<int>(a.types.size()) - 1;
  index_[key] = id;
  return id;
}

}  // namespace clump2d
