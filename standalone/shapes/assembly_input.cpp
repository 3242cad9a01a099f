// Reading the [assembly] table: errors, typed getters, paths, the generation options (assembly_input.hpp).
#include "shapes/assembly_input.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "core/data_dir.hpp"
#include "shapes/shape_library.hpp"

namespace clump2d {

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

namespace {

// Whether `p` names something; a path that cannot be resolved (a symbolic-link loop, a component
// that is not a directory, no permission) is the key's error, with the reason, not a crash.
bool path_exists(const Context& ctx, const std::string& key, const std::filesystem::path& p) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(p, ec);
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
    throw ctx.error(key, "'" + p.string() + "' cannot be reached: " + ec.message());
  return std::filesystem::exists(st);
}

}  // namespace

std::filesystem::path resolve(const Context& ctx, const std::string& key, const std::string& text, bool must_exist) {
  std::filesystem::path p(text);
  if (p.is_absolute()) {
    if (must_exist && !path_exists(ctx, key, p)) throw ctx.error(key, "'" + text + "' does not exist");
    return p;
  }
  std::filesystem::path a = ctx.scene_dir / p;
  if (!must_exist || path_exists(ctx, key, a)) return a;
  std::filesystem::path b = data_path(p);
  if (path_exists(ctx, key, b)) return b;
  throw ctx.error(key, "'" + text + "' not found relative to the scene directory (" + ctx.scene_dir.string() +
                           ") nor to the data directory (" + data_dir_text() + ")");
}

double get_double(const Context& ctx, const toml::table& t, const char* key, double def, double lo, double hi,
                  bool lo_open) {
  const toml::node* n = t.get(key);
  if (!n) return def;
  std::optional<double> v = n->value<double>();
  if (!v || !(n->is_floating_point() || n->is_integer())) throw ctx.error(key, "must be a number");
  if (!std::isfinite(*v) || *v > hi || (lo_open ? *v <= lo : *v < lo))
    throw ctx.error(key, fmt(*v) + " is outside " + (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + "]");
  return *v;
}

long get_int(const Context& ctx, const toml::table& t, const char* key, long def, long lo, long hi) {
  const toml::node* n = t.get(key);
  if (!n) return def;
  if (!n->is_integer()) throw ctx.error(key, "must be an integer");
  long v = static_cast<long>(*n->value<std::int64_t>());
  if (v < lo || v > hi) throw ctx.error(key, std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::string get_choice(const Context& ctx, const toml::table& t, const char* key, const std::string& def,
                       const std::vector<std::string>& choices) {
  const toml::node* n = t.get(key);
  if (!n) return def;
  if (!n->is_string()) throw ctx.error(key, "must be a string");
  std::string v = *n->value<std::string>();
  if (std::find(choices.begin(), choices.end(), v) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    throw ctx.error(key, "'" + v + "' is not one of: " + list);
  }
  return v;
}

std::string get_string(const Context& ctx, const toml::table& t, const char* key) {
  const toml::node* n = t.get(key);
  if (!n) return "";
  if (!n->is_string() || n->value<std::string>()->empty()) throw ctx.error(key, "must be a non-empty string");
  return *n->value<std::string>();
}

void check_known_keys(const Context& ctx, const toml::table& t, const std::vector<AssemblyKey>& keys) {
  for (const auto& [k, v] : t) {
    (void)v;
    bool known = false;
    for (const AssemblyKey& key : keys) known |= k.str() == key.name;
    if (!known) {
      std::string list;
      for (const AssemblyKey& key : keys) list += (list.empty() ? "" : ", ") + std::string(key.name);
      throw ctx.error(std::string(k.str()), "unknown key; valid keys: " + list);
    }
  }
}

Options read_options(const Context& ctx, const toml::table& t, bool mixture) {
  Options o;
  if (mixture) {
    for (const char* k : {"series", "shapes", "shapes_dir"})
      if (t.get(k))
        throw ctx.error(k, "not allowed together with [[assembly.shape]] (each entry names its own outline or disc; "
                           "a library grain is an entry with outline = \"cases/shapes/g07_high.csv\", units = \"mm\")");
    o.series = "mixture";
  }
  o.shapes_dir_text = t.get("shapes_dir") ? get_string(ctx, t, "shapes_dir") : o.shapes_dir_text;
  if (!mixture) o.series = get_choice(ctx, t, "series", o.series, {"high", "medium", "round", "disc"});
  o.decomposition.tolerance = get_double(ctx, t, "fidelity", 0.02, 0.002, 0.2);
  o.decomposition.min_radius = get_double(ctx, t, "min_radius", 0.03, 0.002, 0.5);
  o.decomposition.max_circles = static_cast<int>(get_int(ctx, t, "max_circles", 0, 0, 1000));
  o.decomposition.method = get_choice(ctx, t, "decomposition", o.decomposition.method, {"greedy", "corners"});
  o.decomposition.descriptor_tolerance = get_double(ctx, t, "descriptor_tolerance", 0.10, 0.01, 1.0);
  o.count = static_cast<int>(get_int(ctx, t, "count", 1000, 1, 2000000));
  o.sizing = get_choice(ctx, t, "sizing", o.sizing, {"gsd", "native"});
  o.size_step = get_double(ctx, t, "size_step", 0.05, 0.0, 0.5);
  o.solid_fraction = get_double(ctx, t, "solid_fraction", 0.40, 0.0, 0.65, true);
  o.aspect = get_double(ctx, t, "aspect", 1.0, 0.1, 10.0);
  o.boundary = get_choice(ctx, t, "boundary", o.boundary, {"periodic", "walls"});
  o.region = get_choice(ctx, t, "region", o.region, {"box", "circle"});
  if (o.region == "circle") {
    // A disc is an open domain: neither a periodic cell nor a wall box, and it has no aspect.
    for (const char* k : {"boundary", "aspect"})
      if (t.get(k)) throw ctx.error(k, "not allowed with region = \"circle\" (an open disc: no cell, no walls, no aspect)");
    o.boundary = "circle";
  }
  o.seed = static_cast<std::uint64_t>(get_int(ctx, t, "seed", 1, 0, std::numeric_limits<long>::max()));
  o.max_attempts = get_int(ctx, t, "max_attempts", 20000, 1, 10000000);
  o.overlap_rule = get_choice(ctx, t, "overlap_rule", o.overlap_rule, {"expand", "keep", "error"});
  // The outline library, for the series form only: a mixture's entries resolve their own outlines.
  if (!mixture) {
    o.shapes_dir = resolve(ctx, "shapes_dir", o.shapes_dir_text, true);
    if (std::error_code ec; !std::filesystem::is_directory(o.shapes_dir, ec))
      throw ctx.error("shapes_dir", "'" + o.shapes_dir.string() + "' is not a directory (the outline library)");
    if (const toml::node* n = t.get("shapes")) {
      const toml::array* arr = n->as_array();
      if (!arr || arr->empty()) throw ctx.error("shapes", "must be a non-empty array of shape names");
      for (const toml::node& e : *arr) {
        if (!e.is_string()) throw ctx.error("shapes", "must be an array of strings");
        o.shapes.push_back(*e.value<std::string>());
      }
    } else {
      for (int i = 0; i < kLibraryTypes; ++i) o.shapes.push_back(library_name(i));
    }
  }
  if (const toml::node* n = t.get("gsd")) {
    if (o.sizing == "native") throw ctx.error("gsd", "given, but sizing = \"native\" ignores it");
    const toml::array* arr = n->as_array();
    if (!arr || arr->size() < 2) throw ctx.error("gsd", "must be an array of at least two [d_mm, percent_passing] rows");
    for (const toml::node& row : *arr) {
      const toml::array* r = row.as_array();
      if (!r || r->size() != 2 || !(*r)[0].value<double>() || !(*r)[1].value<double>())
        throw ctx.error("gsd", "every row must be [d_mm, percent_passing]");
      const double d_mm = *(*r)[0].value<double>(), pct = *(*r)[1].value<double>();
      // Grain sizes from 1 um to 10 m: outside, areas and inertias (d^2, d^4) leave the double
      // range's useful part, and nan or inf would pass the ordering checks below unnoticed.
      if (!std::isfinite(d_mm) || !std::isfinite(pct))
        throw ctx.error("gsd", "row [" + fmt(d_mm) + ", " + fmt(pct) + "] is not finite");
      if (d_mm < 1e-3 || d_mm > 1e4) throw ctx.error("gsd", "diameter " + fmt(d_mm) + " mm is outside [0.001, 10000] mm");
      if (pct < 0.0 || pct > 100.0) throw ctx.error("gsd", "percent passing " + fmt(pct) + " is outside [0, 100]");
      o.gsd.emplace_back(d_mm * 1e-3, pct / 100.0);
    }
  } else {
    // Default close to the seed paper's Figure 5: equivalent diameters 10 to 40 mm.
    o.gsd = {{0.010, 0.0}, {0.020, 0.40}, {0.030, 0.75}, {0.040, 1.0}};
  }
  for (std::size_t k = 0; k < o.gsd.size(); ++k) {
    if (!(o.gsd[k].first > 0)) throw ctx.error("gsd", "diameters must be > 0");
    if (k && !(o.gsd[k].first > o.gsd[k - 1].first)) throw ctx.error("gsd", "diameters must be strictly increasing");
    if (k && o.gsd[k].second < o.gsd[k - 1].second) throw ctx.error("gsd", "percent passing must not decrease");
  }
  if (o.gsd.front().second != 0.0 || std::abs(o.gsd.back().second - 1.0) > 1e-12)
    throw ctx.error("gsd", "percent passing must start at 0 and end at 100");
  return o;
}

}  // namespace clump2d
