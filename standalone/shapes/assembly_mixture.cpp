// [[assembly.shape]] entries and the mixture draw (assembly_mixture.hpp has the rules).
#include "shapes/assembly_mixture.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "core/input_file.hpp"
#include "shapes/gsd_sampler.hpp"

namespace clump2d {

namespace {

constexpr std::size_t kMaxEntries = 1000;  // each entry is decomposed once: keep a scene's cost bounded

// Entry names become the grains file's shape column and type-name prefixes: CSV-safe, no paths.
bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64 || s == "." || s == "..") return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == '+';
  });
}

double metres_per_unit(const std::string& units) { return units == "mm" ? 1e-3 : units == "um" ? 1e-6 : 1.0; }

std::string unit_words(const std::string& units) {
  return units == "mm" ? "millimetres" : units == "um" ? "micrometres" : "metres";
}

const char* kDecompositionKeys[] = {"fidelity", "min_radius", "max_circles", "decomposition", "descriptor_tolerance"};

MixtureEntry read_entry(const Context& ctx, const toml::table& t, const Options& o, std::size_t count) {
  // Keys that belong to [assembly] as a whole get their own reason, not just "unknown key".
  if (t.get("fraction_by")) throw ctx.error("fraction_by", "is an [assembly] key: one basis for every entry");
  if (t.get("gsd")) throw ctx.error("gsd", "one gsd for the whole assembly ([assembly] gsd): every entry's grains follow it");
  check_known_keys(ctx, t, assembly_shape_keys());
  MixtureEntry e;
  BaseShape& b = e.base;
  const toml::node* disc = t.get("disc");
  const toml::node* outline = t.get("outline");
  if (disc && !disc->is_boolean()) throw ctx.error("disc", "must be true or false");
  const bool is_disc = disc && *disc->value<bool>();
  if (disc && !is_disc) throw ctx.error("disc", "disc = false is no shape: give outline = \"FILE\" (with units) instead");
  if (is_disc && outline) throw ctx.error("disc", "give either outline or disc = true, not both");
  if (!is_disc && !outline)
    throw InputError(ctx.file, "assembly." + ctx.prefix.substr(0, ctx.prefix.size() - 1),
                     "needs outline = \"FILE\" with units = \"m\" | \"mm\" | \"um\", or disc = true");
  b.series = is_disc ? "disc" : "outline";
  b.decomposition = o.decomposition;
  if (is_disc) {
    // A disc is one circle: decomposition knobs and units would be silently ignored.
    for (const char* k : kDecompositionKeys)
      if (t.get(k)) throw ctx.error(k, "a disc is one circle: no decomposition keys");
    if (t.get("units")) throw ctx.error("units", "a disc has no outline file to give units for");
    if (o.sizing == "native")
      throw ctx.error("disc", "sizing = \"native\" draws every grain at its outline's own size; a disc has none "
                              "(use sizing = \"gsd\")");
    make_disc_base(b);
  } else {
    const std::string text = get_string(ctx, t, "outline");
    // The types file records the path as written, in a CSV without quoting.
    if (text.find_first_of(",\n\r") != std::string::npos)
      throw ctx.error("outline", "'" + text + "' contains a comma or line break, which the assembly CSV cannot record");
    if (!t.get("units"))
      throw ctx.error("units", "required with outline: \"m\", \"mm\" or \"um\", the unit of the file's coordinates");
    b.units = get_choice(ctx, t, "units", "", {"m", "mm", "um"});
    const std::filesystem::path path = resolve(ctx, "outline", text, true);
    check_input_file(path, "outline file", kMaxOutlineBytes, ctx.file, "assembly." + ctx.prefix + "outline");
    Outline ring;
    try {
      OutlineText raw = read_outline_unscaled(path);
      if (!raw.declared_units.empty() && raw.declared_units != b.units)
        throw ctx.error("units", "\"" + b.units + "\", but the header of '" + path.string() + "' declares x_" +
                                     raw.declared_units + " (" + unit_words(raw.declared_units) +
                                     "); make them agree");
      ring = std::move(raw.outline);
      for (Point& p : ring.vertices) {
        p.x *= metres_per_unit(b.units);
        p.y *= metres_per_unit(b.units);
      }
      validate_outline(ring, path.string());
    } catch (const InputError& err) {
      if (err.key().rfind("assembly.", 0) == 0) throw;
      throw ctx.error("outline", "'" + path.string() + "': " + err.reason());
    }
    b.outline_file = text;
    b.decomposition.tolerance = get_double(ctx, t, "fidelity", o.decomposition.tolerance, 0.002, 0.2);
    b.decomposition.min_radius = get_double(ctx, t, "min_radius", o.decomposition.min_radius, 0.002, 0.5);
    b.decomposition.max_circles = static_cast<int>(get_int(ctx, t, "max_circles", o.decomposition.max_circles, 0, 1000));
    b.decomposition.method = get_choice(ctx, t, "decomposition", o.decomposition.method, {"greedy", "corners"});
    b.decomposition.descriptor_tolerance =
        get_double(ctx, t, "descriptor_tolerance", o.decomposition.descriptor_tolerance, 0.01, 1.0);
    // At its own size the outline is a grain: the gsd's size range (1 um to 10 m) catches a unit
    // mistake (a 20 mm grain read as 20 m) before it becomes an absurd scene.
    const double deq = equivalent_diameter(signed_area(ring.vertices));
    if (o.sizing == "native" && !(deq >= 1e-6 && deq <= 10.0))
      throw ctx.error("units", "with units = \"" + b.units + "\" the outline's equivalent diameter is " + fmt(deq) +
                                   " m, outside [1e-6, 10] m (sizing = \"native\" uses it as is); wrong units?");
    e.ring = std::move(ring.vertices);
  }
  std::string name = t.get("name") ? get_string(ctx, t, "name")
                                   : (is_disc ? std::string("disc") : std::filesystem::path(b.outline_file).stem().string());
  if (!valid_name(name))
    throw ctx.error("name", "'" + name + "' is not a plain name (letters, digits, _ - . +; at most 64 characters)" +
                                (t.get("name") ? "" : "; give the entry a name"));
  b.key = b.shape = b.type_prefix = name;
  if (count > 1 && !t.get("fraction"))
    throw ctx.error("fraction", "required when there is more than one [[assembly.shape]] entry");
  e.fraction = get_double(ctx, t, "fraction", 1.0, 0.0, 1.0, true);
  return e;
}

// floor(f_k n), the leftover grains to the largest remainders (ties: the earlier entry).
std::vector<int> largest_remainder(const std::vector<double>& f, int n) {
  std::vector<int> c(f.size());
  std::vector<double> rem(f.size());
  int left = n;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double q = f[k] * n;
    c[k] = static_cast<int>(std::floor(q));
    rem[k] = q - c[k];
    left -= c[k];
  }
  std::vector<std::size_t> by(f.size());
  std::iota(by.begin(), by.end(), 0);
  std::stable_sort(by.begin(), by.end(), [&](std::size_t a, std::size_t b) { return rem[a] > rem[b]; });
  for (std::size_t j = 0; left > 0; j = (j + 1) % by.size(), --left) ++c[by[j]];
  return c;
}

}  // namespace

Mixture read_mixture(const Context& ctx, const toml::table& assembly, const Options& o) {
  Mixture m;
  const toml::array* arr = assembly.get("shape")->as_array();
  if (!arr || arr->empty() || !arr->is_array_of_tables())
    throw ctx.error("shape", "must be [[assembly.shape]] tables (an array of tables), at least one");
  if (arr->size() > kMaxEntries)
    throw ctx.error("shape", std::to_string(arr->size()) + " entries, above the limit of " + std::to_string(kMaxEntries));
  m.basis = get_choice(ctx, assembly, "fraction_by", m.basis, {"number", "mass"});
  double sum = 0.0;
  std::string terms;
  for (std::size_t k = 0; k < arr->size(); ++k) {
    const Context sub = ctx.within("shape[" + std::to_string(k) + "].");
    MixtureEntry e = read_entry(sub, *arr->get(k)->as_table(), o, arr->size());
    for (std::size_t j = 0; j < m.entries.size(); ++j)
      if (m.entries[j].base.shape == e.base.shape)
        throw sub.error("name", "'" + e.base.shape + "' is already the name of shape[" + std::to_string(j) +
                                    "]; give each entry its own name");
    sum += e.fraction;
    terms += (terms.empty() ? "" : " + ") + fmt(e.fraction);
    m.entries.push_back(std::move(e));
  }
  if (std::abs(sum - 1.0) > 1e-9) {
    std::ostringstream s;
    s.precision(12);
    s << sum;
    throw ctx.error("shape[*].fraction", "the fractions (by " + m.basis + ") sum to " + s.str() + " (" + terms +
                                             "), not 1 (within 1e-9)");
  }
  // Decomposed only once every entry is known to be valid: an input error costs no decomposition,
  // and a set of entries the assembly's budget cannot pay (decompose_cost.hpp) none either.
  double estimate = 0.0;
  for (std::size_t k = 0; k < m.entries.size(); ++k) {
    const MixtureEntry& e = m.entries[k];
    if (e.base.disc) continue;
    const DecompositionOptions& d = e.base.decomposition;
    const double one = decomposition_estimate(e.ring, d);
    if (one > d.work_budget)
      throw ctx.within("shape[" + std::to_string(k) + "].")
          .error("fidelity", "'" + e.base.outline_file + "': " +
                                 decomposition_cost_reason(one, d.work_budget, "", d.tolerance, d.min_radius, e.ring.size()));
    estimate += one;
  }
  if (estimate > kAssemblyDecompositionWorkBudget)
    throw ctx.error("shape", "decomposing the " + std::to_string(m.entries.size()) + " outlines needs an estimated " +
                                 fmt(estimate) + " evaluations up front, above the assembly's budget of " +
                                 fmt(kAssemblyDecompositionWorkBudget) + " (about 1.7 ns each; "
                                 "standalone/shapes/decompose_cost.hpp): fewer entries, or a larger fidelity or min_radius");
  double budget_left = kAssemblyDecompositionWorkBudget;
  for (std::size_t k = 0; k < m.entries.size(); ++k) {
    MixtureEntry& e = m.entries[k];
    if (e.base.disc) continue;
    const Context sub = ctx.within("shape[" + std::to_string(k) + "].");
    try {
      decompose_base(e.base, e.ring, budget_left, sub, "fidelity", e.base.outline_file);
    } catch (const InputError&) {
      throw;
    } catch (const std::runtime_error& err) {
      // The entry's fault (a needle or sliver thinner than min_radius, a circle budget below its
      // corners), so the error names it (exit 2), not an internal failure.
      throw sub.error("outline", "'" + e.base.outline_file + "' cannot be decomposed: " + err.what() +
                                     (std::string(err.what()).find("budget") != std::string::npos
                                          ? " (raise max_circles)"
                                          : " (the outline is thinner than its smallest circle: lower min_radius, or widen "
                                            "the outline)"));
    }
  }
  return m;
}

void draw_mixture(Assembly& a, const Mixture& m, const Options& o, Rng& rng) {
  const int n = o.count;
  const std::size_t K = m.entries.size();
  const bool native = o.sizing == "native";
  // Sizes: the series form's stratified draw (one draw in each 1/n quantile band), then shuffled.
  GsdSampler gsd(o.gsd);
  std::vector<double> d(n);
  for (int i = 0; i < n; ++i) d[i] = gsd((i + rng.uniform()) / n);
  for (int i = n - 1; i > 0; --i) std::swap(d[i], d[static_cast<int>(rng.uniform() * (i + 1))]);
  TypeCache cache(o.size_step);
  // Fractions renormalised (they sum to 1 within 1e-9) so that the targets add up exactly.
  std::vector<double> f(K);
  double sum = 0;
  for (const MixtureEntry& e : m.entries) sum += e.fraction;
  for (std::size_t k = 0; k < K; ++k) f[k] = m.entries[k].fraction / sum;
  // Area (m^2 per unit thickness) grain i would have as entry k.
  auto area = [&](int i, std::size_t k) {
    const BaseShape& b = m.entries[k].base;
    const double deq = native ? b.deq : cache.snapped(d[i]);
    return b.unit_area * deq * deq;
  };
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return d[x] > d[y]; });
  std::vector<int> entry(n, 0);
  if (m.basis == "number") {
    const std::vector<int> count = largest_remainder(f, n);
    std::vector<int> used(K, 0);
    for (int j = 0; j < n; ++j) {
      std::size_t best = K;
      double best_gap = -std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < K; ++k) {
        if (used[k] >= count[k]) continue;
        const double gap = count[k] * (j + 1.0) / n - used[k];
        if (gap > best_gap) {
          best = k;
          best_gap = gap;
        }
      }
      entry[order[j]] = static_cast<int>(best);
      ++used[best];
    }
  } else {
    double total = 0;
    std::vector<double> mass(K, 0.0);
    for (int j = 0; j < n; ++j) {
      const int i = order[j];
      std::size_t best = 0;
      double best_gap = -std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < K; ++k) {
        const double gap = f[k] * (total + area(i, k)) - mass[k];
        if (gap > best_gap) {
          best = k;
          best_gap = gap;
        }
      }
      entry[i] = static_cast<int>(best);
      const double ai = area(i, best);
      total += ai;
      mass[best] += ai;
    }
  }
  for (int i = 0; i < n; ++i) {
    const BaseShape& b = m.entries[entry[i]].base;
    const int type = native ? cache.get(a, b, 0.0, 1.0) : cache.get(a, b, d[i], 0.0);
    a.grains.push_back({type, 0, 0, 0});
  }
  // Realized fractions, from the types' exact disc-union areas.
  std::vector<int> grains(K, 0);
  std::vector<double> mass(K, 0.0);
  double total = 0;
  for (int i = 0; i < n; ++i) {
    ++grains[entry[i]];
    mass[entry[i]] += a.types[a.grains[i].type].area;
    total += a.types[a.grains[i].type].area;
  }
  a.report.fraction_by = m.basis;
  a.notes.clear();
  a.notes.push_back("mixture fraction_by=" + m.basis + " shapes=" + std::to_string(K) +
                    " (per [[assembly.shape]] entry: target fraction, realized number and mass fractions)");
  for (std::size_t k = 0; k < K; ++k) {
    const BaseShape& b = m.entries[k].base;
    AssemblyShare s{b.shape, m.entries[k].fraction, grains[k], static_cast<double>(grains[k]) / n, mass[k] / total};
    a.report.shares.push_back(s);
    std::ostringstream l;
    l.precision(12);
    l << "shape " << k << " name=" << b.shape;
    if (b.disc) l << " disc=true";
    else
      l << " outline=" << b.outline_file << " units=" << b.units << " decomposition=" << b.decomposition.method
        << " fidelity=" << b.decomposition.tolerance << " min_radius=" << b.decomposition.min_radius
        << " max_circles=" << b.decomposition.max_circles;
    l << " fraction=" << s.target << " grains=" << s.grains << " number_fraction=" << s.number_fraction
      << " mass_fraction=" << s.mass_fraction;
    a.notes.push_back(l.str());
  }
}

}  // namespace clump2d
