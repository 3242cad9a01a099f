#include "cli/compare_command.hpp"

#include "cli/cli_errors.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "core/input_error.hpp"
#include "core/state_io.hpp"

namespace clump2d {

namespace {

namespace fs = std::filesystem;
constexpr double kRad2Deg = 180.0 / M_PI;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The shear stage of one run: eps_a (compression positive, from the start of shear), sin(phi_mob)
// and eps_v (dilation positive), sorted by eps_a.
struct Curve {
  std::vector<double> x, s, v;
};

struct Run {
  std::string dir, name, label, scene;
  Curve c;
};

// Settings of the comparison ([compare] table of the tolerance file, some also on the command line).
struct Settings {
  int points = 201;                 // grid points on the common eps_a range
  double dilation_strain = 0.18;    // eps_a of the dilation value (paper Tables 3, 5)
  double residual_window = 0.02;    // residual = mean sin(phi) over the last this much eps_a
  double band_sigma = 2.0;          // ensemble band = mean +- band_sigma * sd
  double max_strain = std::numeric_limits<double>::infinity();  // compare up to this eps_a at most
};

// Tolerance keys: name -> (metric it bounds, doc). Absolute bounds on |B - A| unless said.
struct TolKey {
  const char* key;
  const char* metric;
  const char* doc;
};
const TolKey kTolKeys[] = {
    {"peak_sin_phi", "d_sin_phi_peak", "abs(delta peak sin(phi))"},
    {"peak_phi_deg", "d_phi_max_deg", "abs(delta peak phi) in degrees"},
    {"eps_a_at_peak", "d_eps_a_at_peak", "abs(delta eps_a at the peak)"},
    {"rms_sin_phi", "rms_d_sin_phi", "RMS of delta sin(phi) on the grid"},
    {"max_sin_phi", "max_abs_d_sin_phi", "max abs(delta sin(phi)) on the grid"},
    {"dilation", "d_dilation", "abs(delta eps_v) at dilation_strain (or the largest common eps_a)"},
    {"rms_eps_v", "rms_d_eps_v", "RMS of delta eps_v on the grid"},
    {"max_eps_v", "max_abs_d_eps_v", "max abs(delta eps_v) on the grid"},
    {"residual_phi_deg", "d_phi_residual_deg", "abs(delta residual phi) in degrees"},
    {"band_fraction_sin_phi", "inside_band_sin_phi",
     "ensembles: least fraction of grid points where abs(delta mean sin(phi)) <= the band (a lower bound)"},
    {"band_fraction_eps_v", "inside_band_eps_v", "ensembles: same for eps_v (a lower bound)"},
};
const char* kCompareKeys[] = {"points", "dilation_strain", "residual_window", "band_sigma", "max_strain"};

struct Tolerances {
  std::vector<std::pair<std::string, double>> limits;  // in file order of kTolKeys
  bool given = false;
};

std::string valid_list(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

void read_tolerance_file(const std::string& path, Settings& set, Tolerances& tol) {
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << e.description() << " (line " << e.source().begin.line << ")";
    throw InputError(path, "", m.str());
  }
  std::vector<std::string> tol_names, cmp_names;
  for (const TolKey& k : kTolKeys) tol_names.push_back(k.key);
  for (const char* k : kCompareKeys) cmp_names.push_back(k);
  for (auto&& [k, node] : t) {
    const std::string key(k.str());
    if (key != "tolerance" && key != "compare")
      throw InputError(path, key, "unknown section; valid: [tolerance], [compare]");
    if (!node.is_table()) throw InputError(path, key, "must be a table");
  }
  auto number = [&](const toml::node& n, const std::string& key) {
    if (auto d = n.value<double>()) return *d;
    throw InputError(path, key, "must be a number");
  };
  if (const toml::table* tt = t["tolerance"].as_table()) {
    std::map<std::string, double> given;
    for (auto&& [k, node] : *tt) {
      const std::string key(k.str());
      if (std::find(tol_names.begin(), tol_names.end(), key) == tol_names.end())
        throw InputError(path, "tolerance." + key, "unknown key; valid: " + valid_list(tol_names));
      const double x = number(node, "tolerance." + key);
      if (!(x >= 0.0) || !std::isfinite(x)) throw InputError(path, "tolerance." + key, "must be finite and >= 0");
      if (key.rfind("band_fraction", 0) == 0 && x > 1.0) throw InputError(path, "tolerance." + key, "is a fraction in [0, 1]");
      given[key] = x;
    }
    for (const TolKey& k : kTolKeys)
      if (given.count(k.key)) tol.limits.emplace_back(k.key, given[k.key]);
  }
  if (const toml::table* ct = t["compare"].as_table()) {
    for (auto&& [k, node] : *ct) {
      const std::string key(k.str()), full = "compare." + key;
      if (std::find(cmp_names.begin(), cmp_names.end(), key) == cmp_names.end())
        throw InputError(path, full, "unknown key; valid: " + valid_list(cmp_names));
      const double x = number(node, full);
      if (key == "points") {
        if (x < 3 || x > 1e6 || x != std::floor(x)) throw InputError(path, full, "integer in [3, 1000000]");
        set.points = static_cast<int>(x);
      } else if (key == "dilation_strain") {
        if (!(x > 0 && x <= 2)) throw InputError(path, full, "must be in (0, 2]");
        set.dilation_strain = x;
      } else if (key == "residual_window") {
        if (!(x > 0 && x <= 2)) throw InputError(path, full, "must be in (0, 2]");
        set.residual_window = x;
      } else if (key == "band_sigma") {
        if (!(x >= 0 && x <= 100)) throw InputError(path, full, "must be in [0, 100]");
        set.band_sigma = x;
      } else if (key == "max_strain") {
        if (!(x > 0)) throw InputError(path, full, "must be > 0");
        set.max_strain = x;
      }
    }
  }
  tol.given = true;
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  for (char ch : line) {
    if (ch == ',') {
      f.push_back(cur);
      cur.clear();
    } else if (ch != '\r') {
      cur += ch;
    }
  }
  f.push_back(cur);
  return f;
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && std::isfinite(out);
}

// Label of the engine that wrote a run: summary.json "engine" (its first word, lower case:
// "LIGGGHTS 3.8.0 (...)" -> "liggghts"), else "yade" when "version" says yade, else "native".
std::string engine_label(const nlohmann::json& j) {
  auto first_word = [](std::string s) {
    const auto p = s.find_first_of(" \t(");
    if (p != std::string::npos) s = s.substr(0, p);
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
  };
  if (j.contains("engine") && j["engine"].is_string() && !j["engine"].get<std::string>().empty())
    return first_word(j["engine"].get<std::string>());
  if (j.contains("version") && j["version"].is_string()) {
    const std::string v = first_word(j["version"].get<std::string>());
    if (v == "yade" || v == "liggghts") return v;
  }
  return "native";
}

Run load_run(const std::string& spec) {
  Run r;
  std::string dir = spec, label;
  // LABEL=DIR sets the label by hand (a label has no path separator).
  const auto eq = spec.find('=');
  if (eq != std::string::npos && eq > 0 && spec.substr(0, eq).find('/') == std::string::npos) {
    label = spec.substr(0, eq);
    dir = spec.substr(eq + 1);
  }
  r.dir = dir;
  const fs::path series = fs::path(dir) / "series.csv";
  std::ifstream in(series);
  if (!in) throw InputError(series.string(), "", "cannot open (is this a run directory?)");
  std::string line;
  if (!std::getline(in, line)) throw InputError(series.string(), "", "empty file");
  const auto header = split_csv_line(line);
  auto col = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw InputError(series.string(), name, "column missing from the header");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t ci_stage = col("stage"), ci_x = col("eps_a"), ci_v = col("eps_v"), ci_s = col("sin_phi");
  const std::size_t need = std::max({ci_stage, ci_x, ci_v, ci_s});
  std::vector<std::array<double, 3>> pts;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto f = split_csv_line(line);
    if (f.size() <= need || f[ci_stage] != "shear") continue;
    double x, s, v;
    if (!parse_double(f[ci_x], x) || !parse_double(f[ci_s], s) || !parse_double(f[ci_v], v)) continue;
    pts.push_back({x, s, v});
  }
  if (pts.size() < 2)
    throw InputError(series.string(), "stage", "fewer than 2 rows with stage == \"shear\" and finite eps_a, sin_phi, eps_v");
  std::stable_sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
  for (const auto& p : pts) {
    r.c.x.push_back(p[0]);
    r.c.s.push_back(p[1]);
    r.c.v.push_back(p[2]);
  }
  nlohmann::json summary = nlohmann::json::object();
  const fs::path sp = fs::path(dir) / "summary.json";
  if (fs::exists(sp)) {
    std::ifstream sj(sp);
    try {
      summary = nlohmann::json::parse(sj);
    } catch (const std::exception& e) {
      throw InputError(sp.string(), "", std::string("not valid JSON: ") + e.what());
    }
  }
  r.label = label.empty() ? engine_label(summary) : label;
  if (summary.contains("scene") && summary["scene"].is_string()) r.scene = summary["scene"].get<std::string>();
  fs::path p(dir);
  if (!p.has_filename()) p = p.parent_path();
  r.name = p.filename().string();
  if (r.name.empty() || r.name == ".") r.name = dir;
  std::replace(r.name.begin(), r.name.end(), ',', '_');
  return r;
}

// Linear interpolation of field f of c at eps_a = x (held constant beyond the ends).
double interp(const Curve& c, const std::vector<double>& f, double x) {
  if (x <= c.x.front()) return f.front();
  if (x >= c.x.back()) return f.back();
  const auto it = std::upper_bound(c.x.begin(), c.x.end(), x);
  const std::size_t i = static_cast<std::size_t>(it - c.x.begin());
  const double x0 = c.x[i - 1], x1 = c.x[i];
  if (x1 <= x0) return f[i];
  const double w = (x - x0) / (x1 - x0);
  return f[i - 1] + w * (f[i] - f[i - 1]);
}

// Scalars of one curve on the range [lo, hi].
struct Scalars {
  double sin_phi_max = kNaN, eps_a_at_peak = kNaN, phi_max_deg = kNaN, dilation = kNaN, phi_residual_deg = kNaN;
};

double asin_deg(double s) { return std::asin(std::clamp(s, -1.0, 1.0)) * kRad2Deg; }

Scalars scalars(const Curve& c, double lo, double hi, double dil_strain, double window) {
  Scalars r;
  // Peak over the rows inside the range and the interpolated ends.
  r.sin_phi_max = interp(c, c.s, lo);
  r.eps_a_at_peak = lo;
  for (std::size_t i = 0; i < c.x.size(); ++i)
    if (c.x[i] >= lo && c.x[i] <= hi && c.s[i] > r.sin_phi_max) {
      r.sin_phi_max = c.s[i];
      r.eps_a_at_peak = c.x[i];
    }
  const double s_hi = interp(c, c.s, hi);
  if (s_hi > r.sin_phi_max) {
    r.sin_phi_max = s_hi;
    r.eps_a_at_peak = hi;
  }
  r.phi_max_deg = asin_deg(r.sin_phi_max);
  r.dilation = interp(c, c.v, dil_strain);
  // Residual: mean sin(phi) over the rows in [hi - window, hi] (as summary.json's phi_residual_deg).
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < c.x.size(); ++i)
    if (c.x[i] >= hi - window && c.x[i] <= hi) {
      sum += c.s[i];
      ++n;
    }
  r.phi_residual_deg = asin_deg(n ? sum / n : s_hi);
  return r;
}

struct Check {
  std::string key;
  double value, limit;
  bool pass;
};

struct Pair {
  std::string kind, a, b;  // kind: "run" or "ensemble"
  bool judged = false;
  double lo = 0, hi = 0, dil_strain = 0;
  std::vector<std::pair<std::string, double>> metrics;
  std::vector<Check> checks;
  bool pass() const {
    for (const Check& c : checks)
      if (!c.pass) return false;
    return true;
  }
  double metric(const std::string& k) const {
    for (const auto& [n, v] : metrics)
      if (n == k) return v;
    return kNaN;
  }
};

// The ensemble of one label on the global grid.
struct Group {
  std::string label;
  std::vector<std::size_t> members;
  Curve mean;                            // on the grid
  std::vector<double> sd_s, sd_v;        // sample sd per grid point (0 for one member)
  std::map<std::string, double> sd;      // sd of the member scalars (same keys as the pair metrics' base names)
  std::map<std::string, double> avg;     // mean of the member scalars
};

double dilation_strain_for(const Settings& set, double hi) { return hi >= set.dilation_strain ? set.dilation_strain : hi; }

// Differences B - A on [lo, hi]. sd_* (optional) is the combined band half-width per grid point / k.
Pair compare_curves(const Curve& A, const Curve& B, const Settings& set, double lo, double hi) {
  Pair p;
  p.lo = lo;
  p.hi = hi;
  p.dil_strain = dilation_strain_for(set, hi);
  const Scalars sa = scalars(A, lo, hi, p.dil_strain, set.residual_window);
  const Scalars sb = scalars(B, lo, hi, p.dil_strain, set.residual_window);
  double ss = 0, smax = 0, vs = 0, vmax = 0;
  for (int i = 0; i < set.points; ++i) {
    const double x = lo + (hi - lo) * i / (set.points - 1);
    const double ds = interp(B, B.s, x) - interp(A, A.s, x);
    const double dv = interp(B, B.v, x) - interp(A, A.v, x);
    ss += ds * ds;
    vs += dv * dv;
    smax = std::max(smax, std::fabs(ds));
    vmax = std::max(vmax, std::fabs(dv));
  }
  p.metrics = {{"sin_phi_peak_a", sa.sin_phi_max},
               {"sin_phi_peak_b", sb.sin_phi_max},
               {"d_sin_phi_peak", sb.sin_phi_max - sa.sin_phi_max},
               {"d_phi_max_deg", sb.phi_max_deg - sa.phi_max_deg},
               {"d_eps_a_at_peak", sb.eps_a_at_peak - sa.eps_a_at_peak},
               {"rms_d_sin_phi", std::sqrt(ss / set.points)},
               {"max_abs_d_sin_phi", smax},
               {"dilation_a", sa.dilation},
               {"dilation_b", sb.dilation},
               {"d_dilation", sb.dilation - sa.dilation},
               {"rms_d_eps_v", std::sqrt(vs / set.points)},
               {"max_abs_d_eps_v", vmax},
               {"d_phi_residual_deg", sb.phi_residual_deg - sa.phi_residual_deg}};
  return p;
}

// Checks of a pair against the tolerances. widen(metric) is added to the limit (ensembles: the
// band), lower-bound keys (band fractions) are checked as value >= limit.
void judge(Pair& p, const Tolerances& tol, const std::map<std::string, double>& widen) {
  for (const auto& [key, limit] : tol.limits) {
    const TolKey* tk = nullptr;
    for (const TolKey& k : kTolKeys)
      if (key == k.key) tk = &k;
    const double v = p.metric(tk->metric);
    const bool lower = key.rfind("band_fraction", 0) == 0;
    if (lower && p.kind != "ensemble") continue;
    if (std::isnan(v)) {
      p.checks.push_back({key, v, limit, false});
      continue;
    }
    if (lower) {
      p.checks.push_back({key, v, limit, v >= limit});
    } else {
      const auto w = widen.find(tk->metric);
      const double lim = limit + (w == widen.end() ? 0.0 : w->second);
      p.checks.push_back({key, std::fabs(v), lim, std::fabs(v) <= lim});
    }
  }
}

std::string fmt(double x, const char* f = "%.6g") {
  if (std::isnan(x)) return "";
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

std::string md_num(double x, const char* f = "%.4g") {
  const std::string s = fmt(x, f);
  return s.empty() ? "–" : s;
}

struct CompareArgs {
  std::vector<std::string> runs;
  std::string tolerance, out = "compare", python = "/usr/bin/python3.11", plot_script;
  bool reference = false, no_plot = false, ensembles = false;
  double max_strain = 0.0;
  int points = 0;
};

int run_compare(const CompareArgs& args) {
  Settings set;
  Tolerances tol;
  if (!args.tolerance.empty()) read_tolerance_file(args.tolerance, set, tol);
  if (args.points > 0) set.points = args.points;
  if (args.max_strain > 0) set.max_strain = args.max_strain;
  if (args.runs.size() < 2) throw InputError("", "RUN_DIR", "compare needs at least two run directories");

  std::vector<Run> runs;
  for (const auto& spec : args.runs) runs.push_back(load_run(spec));
  {
    // Run names: the directory name; parent/name where two runs share it; then #n.
    std::map<std::string, int> seen;
    for (Run& r : runs) seen[r.name]++;
    for (Run& r : runs)
      if (seen[r.name] > 1) {
        fs::path p = fs::path(r.dir).lexically_normal();
        if (!p.has_filename()) p = p.parent_path();
        const std::string parent = p.parent_path().filename().string();
        if (!parent.empty() && parent != ".") r.name = parent + "/" + r.name;
      }
    seen.clear();
    for (Run& r : runs) seen[r.name]++;
    std::map<std::string, int> k;
    for (Run& r : runs)
      if (seen[r.name] > 1) r.name = r.name + "#" + std::to_string(++k[r.name]);
    for (Run& r : runs) std::replace(r.name.begin(), r.name.end(), ',', '_');
  }

  // Global common range (used for the ensembles and the curves table).
  double glo = -std::numeric_limits<double>::infinity(), ghi = set.max_strain;
  for (const Run& r : runs) {
    glo = std::max(glo, r.c.x.front());
    ghi = std::min(ghi, r.c.x.back());
  }
  if (!(ghi > glo))
    throw InputError("", "RUN_DIR", "the runs have no common eps_a range (shear-stage eps_a ranges do not overlap)");
  const double gdil = dilation_strain_for(set, ghi);

  // Groups by label, in order of first appearance.
  std::vector<Group> groups;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.label == runs[i].label; });
    if (it == groups.end()) {
      groups.push_back({});
      groups.back().label = runs[i].label;
      it = groups.end() - 1;
    }
    it->members.push_back(i);
  }
  // Ensembles only on request (--ensembles): runs that share a label are not necessarily the same
  // case (two native runs of different scenes are not seeds of one ensemble). They need two labels
  // at least, one of them with several runs.
  const bool ensembles = args.ensembles && groups.size() > 1 &&
                         std::any_of(groups.begin(), groups.end(), [](const Group& g) { return g.members.size() > 1; });
  if (args.ensembles && !ensembles)
    std::fprintf(stderr, "clump2d compare: --ensembles needs two engine labels and one with several runs; comparing run pairs\n");

  std::vector<double> grid(set.points);
  for (int i = 0; i < set.points; ++i) grid[i] = glo + (ghi - glo) * i / (set.points - 1);

  const char* scalar_keys[] = {"sin_phi_max", "phi_max_deg", "eps_a_at_peak", "dilation", "phi_residual_deg"};
  auto scalar_value = [](const Scalars& s, const std::string& k) {
    if (k == "sin_phi_max") return s.sin_phi_max;
    if (k == "phi_max_deg") return s.phi_max_deg;
    if (k == "eps_a_at_peak") return s.eps_a_at_peak;
    if (k == "dilation") return s.dilation;
    return s.phi_residual_deg;
  };
  for (Group& g : groups) {
    const std::size_t n = g.members.size();
    g.mean.x = grid;
    g.mean.s.assign(grid.size(), 0.0);
    g.mean.v.assign(grid.size(), 0.0);
    g.sd_s.assign(grid.size(), 0.0);
    g.sd_v.assign(grid.size(), 0.0);
    for (std::size_t i = 0; i < grid.size(); ++i) {
      double ms = 0, mv = 0;
      for (std::size_t m : g.members) {
        ms += interp(runs[m].c, runs[m].c.s, grid[i]);
        mv += interp(runs[m].c, runs[m].c.v, grid[i]);
      }
      ms /= n;
      mv /= n;
      g.mean.s[i] = ms;
      g.mean.v[i] = mv;
      if (n > 1) {
        double qs = 0, qv = 0;
        for (std::size_t m : g.members) {
          qs += std::pow(interp(runs[m].c, runs[m].c.s, grid[i]) - ms, 2);
          qv += std::pow(interp(runs[m].c, runs[m].c.v, grid[i]) - mv, 2);
        }
        g.sd_s[i] = std::sqrt(qs / (n - 1));
        g.sd_v[i] = std::sqrt(qv / (n - 1));
      }
    }
    std::vector<Scalars> sc;
    for (std::size_t m : g.members) sc.push_back(scalars(runs[m].c, glo, ghi, gdil, set.residual_window));
    for (const char* k : scalar_keys) {
      double mean = 0, q = 0;
      for (const Scalars& s : sc) mean += scalar_value(s, k);
      mean /= n;
      for (const Scalars& s : sc) q += std::pow(scalar_value(s, k) - mean, 2);
      g.avg[k] = mean;
      g.sd[k] = n > 1 ? std::sqrt(q / (n - 1)) : 0.0;
    }
  }

  // Run pairs: every pair i < j (or the first run against each other with --reference). Judged
  // unless the runs form ensembles, where the ensemble pairs carry the verdict.
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < runs.size(); ++i)
    for (std::size_t j = i + 1; j < runs.size(); ++j) {
      if (args.reference && i != 0) continue;
      const Run &A = runs[i], &B = runs[j];
      const double lo = std::max(A.c.x.front(), B.c.x.front());
      const double hi = std::min({A.c.x.back(), B.c.x.back(), set.max_strain});
      if (!(hi > lo)) throw InputError("", "RUN_DIR", "runs " + A.dir + " and " + B.dir + " have no common eps_a range");
      Pair p = compare_curves(A.c, B.c, set, lo, hi);
      p.kind = "run";
      p.a = A.name;
      p.b = B.name;
      p.judged = tol.given && !ensembles;
      if (p.judged) judge(p, tol, {});
      pairs.push_back(std::move(p));
    }
  if (ensembles) {
    for (std::size_t i = 0; i < groups.size(); ++i)
      for (std::size_t j = i + 1; j < groups.size(); ++j) {
        if (args.reference && i != 0) continue;
        const Group &A = groups[i], &B = groups[j];
        Pair p = compare_curves(A.mean, B.mean, set, glo, ghi);
        p.kind = "ensemble";
        p.a = A.label + " (n=" + std::to_string(A.members.size()) + ")";
        p.b = B.label + " (n=" + std::to_string(B.members.size()) + ")";
        // Inside-band fractions: |mean_B - mean_A| <= k sqrt(sd_A^2 + sd_B^2) per grid point.
        const double k = set.band_sigma;
        int in_s = 0, in_v = 0;
        double band_s_sq = 0, band_v_sq = 0, band_s_max = 0, band_v_max = 0;
        for (std::size_t g = 0; g < grid.size(); ++g) {
          const double bs = k * std::hypot(A.sd_s[g], B.sd_s[g]), bv = k * std::hypot(A.sd_v[g], B.sd_v[g]);
          // (1e-12: identical curves are inside a zero band despite round-off in the means.)
          in_s += std::fabs(B.mean.s[g] - A.mean.s[g]) <= bs + 1e-12;
          in_v += std::fabs(B.mean.v[g] - A.mean.v[g]) <= bv + 1e-12;
          band_s_sq += bs * bs;
          band_v_sq += bv * bv;
          band_s_max = std::max(band_s_max, bs);
          band_v_max = std::max(band_v_max, bv);
        }
        const double ng = static_cast<double>(grid.size());
        p.metrics.emplace_back("inside_band_sin_phi", in_s / ng);
        p.metrics.emplace_back("inside_band_eps_v", in_v / ng);
        // Scalar tolerances widen by the band of the member scalars; curve tolerances by the band
        // of the curves (its RMS for RMS metrics, its max for max metrics).
        auto comb = [&](const char* key) { return k * std::hypot(A.sd.at(key), B.sd.at(key)); };
        const std::map<std::string, double> widen = {
            {"d_sin_phi_peak", comb("sin_phi_max")},     {"d_phi_max_deg", comb("phi_max_deg")},
            {"d_eps_a_at_peak", comb("eps_a_at_peak")},  {"d_dilation", comb("dilation")},
            {"d_phi_residual_deg", comb("phi_residual_deg")}, {"rms_d_sin_phi", std::sqrt(band_s_sq / ng)},
            {"max_abs_d_sin_phi", band_s_max},           {"rms_d_eps_v", std::sqrt(band_v_sq / ng)},
            {"max_abs_d_eps_v", band_v_max}};
        p.metrics.emplace_back("band_d_sin_phi_peak", widen.at("d_sin_phi_peak"));
        p.metrics.emplace_back("band_d_dilation", widen.at("d_dilation"));
        p.judged = tol.given;
        if (p.judged) judge(p, tol, widen);
        pairs.push_back(std::move(p));
      }
  }
  bool all_pass = true;
  for (const Pair& p : pairs)
    if (p.judged && !p.pass()) all_pass = false;

  // ---- Outputs ----
  const fs::path out(args.out);
  fs::create_directories(out);
  std::vector<Scalars> own;  // each run over its own full shear range
  for (const Run& r : runs)
    own.push_back(scalars(r.c, r.c.x.front(), r.c.x.back(),
                          set.dilation_strain, set.residual_window));
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (runs[i].c.x.back() < set.dilation_strain) own[i].dilation = kNaN;

  {
    std::ostringstream c;
    c << "run,label,dir,shear_rows,eps_a_from,eps_a_to,sin_phi_max,phi_max_deg,eps_a_at_peak,dilation_at_"
      << fmt(set.dilation_strain) << ",phi_residual_deg\n";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const Run& r = runs[i];
      c << r.name << "," << r.label << "," << r.dir << "," << r.c.x.size() << "," << fmt(r.c.x.front()) << ","
        << fmt(r.c.x.back()) << "," << fmt(own[i].sin_phi_max) << "," << fmt(own[i].phi_max_deg) << ","
        << fmt(own[i].eps_a_at_peak) << "," << fmt(own[i].dilation) << "," << fmt(own[i].phi_residual_deg) << "\n";
    }
    write_file_atomic(out / "runs.csv", c.str());
  }
  std::vector<std::string> metric_names;
  for (const Pair& p : pairs)
    for (const auto& [n, v] : p.metrics)
      if (std::find(metric_names.begin(), metric_names.end(), n) == metric_names.end()) metric_names.push_back(n);
  auto verdict = [](const Pair& p) -> std::string {
    if (!p.judged) return p.kind == "run" ? "info" : "not checked";
    return p.pass() ? "pass" : "fail";
  };
  auto failed_keys = [](const Pair& p) {
    std::string f;
    for (const Check& c : p.checks)
      if (!c.pass) f += (f.empty() ? "" : " ") + c.key;
    return f;
  };
  {
    std::ostringstream c;
    c << "kind,a,b,eps_a_from,eps_a_to,dilation_strain";
    for (const auto& n : metric_names) c << "," << n;
    c << ",verdict,failed\n";
    for (const Pair& p : pairs) {
      c << p.kind << "," << p.a << "," << p.b << "," << fmt(p.lo) << "," << fmt(p.hi) << "," << fmt(p.dil_strain);
      for (const auto& n : metric_names) c << "," << fmt(p.metric(n));
      c << "," << verdict(p) << "," << failed_keys(p) << "\n";
    }
    write_file_atomic(out / "pairs.csv", c.str());
  }
  if (ensembles) {
    std::ostringstream c;
    c << "label,n";
    for (const char* k : scalar_keys) c << "," << k << "_mean," << k << "_sd";
    c << "\n";
    for (const Group& g : groups) {
      c << g.label << "," << g.members.size();
      for (const char* k : scalar_keys) c << "," << fmt(g.avg.at(k)) << "," << fmt(g.sd.at(k));
      c << "\n";
    }
    write_file_atomic(out / "groups.csv", c.str());
  }
  {
    std::ostringstream c;
    c << "eps_a";
    for (const Run& r : runs) c << "," << r.name << ":sin_phi," << r.name << ":eps_v";
    for (const Group& g : groups)
      c << ",group:" << g.label << ":sin_phi_mean,group:" << g.label << ":sin_phi_sd,group:" << g.label
        << ":eps_v_mean,group:" << g.label << ":eps_v_sd";
    c << "\n";
    for (std::size_t i = 0; i < grid.size(); ++i) {
      c << fmt(grid[i], "%.8g");
      for (const Run& r : runs) c << "," << fmt(interp(r.c, r.c.s, grid[i]), "%.8g") << "," << fmt(interp(r.c, r.c.v, grid[i]), "%.8g");
      for (const Group& g : groups)
        c << "," << fmt(g.mean.s[i], "%.8g") << "," << fmt(g.sd_s[i], "%.8g") << "," << fmt(g.mean.v[i], "%.8g") << ","
          << fmt(g.sd_v[i], "%.8g");
      c << "\n";
    }
    write_file_atomic(out / "curves.csv", c.str());
  }
  nlohmann::ordered_json j;
  j["format"] = "clump2d-compare-1";
  j["settings"] = {{"points", set.points},
                   {"dilation_strain", set.dilation_strain},
                   {"residual_window", set.residual_window},
                   {"band_sigma", set.band_sigma},
                   {"max_strain", std::isfinite(set.max_strain) ? nlohmann::ordered_json(set.max_strain) : nullptr}};
  j["tolerance_file"] = args.tolerance.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(args.tolerance);
  nlohmann::ordered_json tl = nlohmann::ordered_json::object();
  for (const auto& [k, v] : tol.limits) tl[k] = v;
  j["tolerance"] = tl;
  j["common_eps_a"] = {glo, ghi};
  j["ensembles"] = ensembles;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Run& r = runs[i];
    j["runs"].push_back({{"name", r.name},
                         {"label", r.label},
                         {"dir", fs::absolute(r.dir).lexically_normal().string()},
                         {"scene", r.scene},
                         {"sin_phi_max", own[i].sin_phi_max},
                         {"phi_max_deg", own[i].phi_max_deg},
                         {"eps_a_at_peak", own[i].eps_a_at_peak},
                         {"dilation", std::isnan(own[i].dilation) ? nlohmann::ordered_json(nullptr)
                                                                  : nlohmann::ordered_json(own[i].dilation)},
                         {"phi_residual_deg", own[i].phi_residual_deg}});
  }
  for (const Group& g : groups) {
    nlohmann::ordered_json gj;
    gj["label"] = g.label;
    for (std::size_t m : g.members) gj["members"].push_back(runs[m].name);
    gj["mean"] = g.avg;
    gj["sd"] = g.sd;
    j["groups"].push_back(gj);
  }
  for (const Pair& p : pairs) {
    nlohmann::ordered_json pj;
    pj["kind"] = p.kind;
    pj["a"] = p.a;
    pj["b"] = p.b;
    pj["eps_a_range"] = {p.lo, p.hi};
    pj["dilation_strain"] = p.dil_strain;
    for (const auto& [n, v] : p.metrics) pj[n] = std::isnan(v) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v);
    pj["verdict"] = verdict(p);
    for (const Check& c : p.checks)
      pj["checks"].push_back({{"key", c.key}, {"value", c.value}, {"limit", c.limit}, {"pass", c.pass}});
    j["pairs"].push_back(pj);
  }
  j["pass"] = tol.given ? nlohmann::ordered_json(all_pass) : nlohmann::ordered_json(nullptr);

  // Plots (overlay of every run's curves, ensemble bands).
  bool plotted = false;
  if (!args.no_plot) {
    std::string script = args.plot_script;
    if (script.empty()) script = std::string(CLUMP2D_SOURCE_DIR) + "/validation/plot_compare.py";
    if (!fs::exists(script)) {
      std::cerr << "clump2d compare: warning: plot script " << script << " not found; no PNGs\n";
    } else {
      write_file_atomic(out / "compare.json", j.dump(2) + "\n");
      const std::string cmd = "'" + args.python + "' '" + script + "' '" + out.string() + "'";
      const int rc = std::system(cmd.c_str());
      plotted = rc == 0;
      if (!plotted) std::cerr << "clump2d compare: warning: plotting failed (" << cmd << "); tables are written\n";
    }
  }
  j["plots"] = plotted ? nlohmann::ordered_json({"sin_phi.png", "eps_v.png"}) : nlohmann::ordered_json::array();
  write_file_atomic(out / "compare.json", j.dump(2) + "\n");

  // Markdown.
  std::ostringstream md;
  md << "# clump2d compare\n\n";
  md << "Shear stage only; eps_a counts from the start of shear. Common eps_a range of all runs: " << md_num(glo) << " – "
     << md_num(ghi) << "; grid of " << set.points << " points; residual = mean sin φ over the last "
     << md_num(set.residual_window) << " of eps_a; dilation = eps_v at eps_a = " << md_num(set.dilation_strain)
     << " (or at the largest common eps_a).\n\n";
  md << "## Runs\n\n| run | engine | dir | shear rows | eps_a range | sin φ max | φ max (°) | eps_a at peak | eps_v at "
     << md_num(100 * set.dilation_strain) << " % | φ residual (°) |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Run& r = runs[i];
    md << "| " << r.name << " | " << r.label << " | `" << r.dir << "` | " << r.c.x.size() << " | " << md_num(r.c.x.front())
       << " – " << md_num(r.c.x.back()) << " | " << md_num(own[i].sin_phi_max) << " | " << md_num(own[i].phi_max_deg)
       << " | " << md_num(own[i].eps_a_at_peak) << " | " << md_num(own[i].dilation) << " | "
       << md_num(own[i].phi_residual_deg) << " |\n";
  }
  if (ensembles) {
    md << "\n## Ensembles (mean ± sd over the common range, band = mean ± " << md_num(set.band_sigma)
       << " sd)\n\n| engine | n | sin φ max | φ max (°) | eps_a at peak | dilation | φ residual (°) |\n"
          "|---|---|---|---|---|---|---|\n";
    for (const Group& g : groups) {
      md << "| " << g.label << " | " << g.members.size();
      for (const char* k : scalar_keys) md << " | " << md_num(g.avg.at(k)) << " ± " << md_num(g.sd.at(k), "%.2g");
      md << " |\n";
    }
  }
  auto pair_table = [&](const std::string& kind, const std::string& title) {
    bool any = false;
    for (const Pair& p : pairs) any |= p.kind == kind;
    if (!any) return;
    md << "\n## " << title << " (B − A)\n\n| A | B | eps_a compared | Δ peak sin φ | Δ φ max (°) | Δ eps_a at peak | "
          "RMS Δ sin φ | max abs Δ sin φ | Δ eps_v at | Δ dilation | RMS Δ eps_v | Δ φ residual (°) |";
    if (kind == "ensemble") md << " inside band sin φ | inside band eps_v |";
    md << " verdict |\n|---|---|---|---|---|---|---|---|---|---|---|---|";
    if (kind == "ensemble") md << "---|---|";
    md << "---|\n";
    for (const Pair& p : pairs) {
      if (p.kind != kind) continue;
      md << "| " << p.a << " | " << p.b << " | " << md_num(p.lo) << " – " << md_num(p.hi) << " | "
         << md_num(p.metric("d_sin_phi_peak")) << " | " << md_num(p.metric("d_phi_max_deg")) << " | "
         << md_num(p.metric("d_eps_a_at_peak")) << " | " << md_num(p.metric("rms_d_sin_phi")) << " | "
         << md_num(p.metric("max_abs_d_sin_phi")) << " | " << md_num(p.dil_strain) << " | "
         << md_num(p.metric("d_dilation")) << " | " << md_num(p.metric("rms_d_eps_v")) << " | "
         << md_num(p.metric("d_phi_residual_deg")) << " |";
      if (kind == "ensemble")
        md << " " << md_num(p.metric("inside_band_sin_phi")) << " | " << md_num(p.metric("inside_band_eps_v")) << " |";
      const std::string v = verdict(p), f = failed_keys(p);
      md << " " << (v == "fail" ? "**fail** (" + f + ")" : v) << " |\n";
    }
  };
  pair_table("run", ensembles ? "Run pairs (information; the ensemble pairs carry the verdict)" : "Run pairs");
  pair_table("ensemble", "Ensemble means");
  if (tol.given) {
    md << "\n## Tolerances (`" << args.tolerance << "`)\n\n| key | limit | meaning |\n|---|---|---|\n";
    for (const auto& [k, v] : tol.limits)
      for (const TolKey& t : kTolKeys)
        if (k == t.key) md << "| " << k << " | " << md_num(v) << " | " << t.doc << " |\n";
    if (ensembles)
      md << "\nEnsemble pairs: each absolute limit is widened by the band, " << md_num(set.band_sigma)
         << " × the combined sd of the two ensembles (of the scalar, or the RMS / max over the grid of the curve sd).\n";
    md << "\n**Overall: " << (all_pass ? "pass" : "FAIL") << "**\n";
  } else {
    md << "\nNo tolerance file: differences reported, nothing judged.\n";
  }
  if (plotted) md << "\n![sin φ_mob against eps_a](sin_phi.png)\n\n![eps_v against eps_a](eps_v.png)\n";
  write_file_atomic(out / "compare.md", md.str());

  // Console summary.
  std::printf("compared %zu runs (%zu engine label%s%s) on eps_a %.4g - %.4g; tables in %s\n", runs.size(), groups.size(),
              groups.size() == 1 ? "" : "s", ensembles ? ", ensembles" : "", glo, ghi, out.string().c_str());
  for (const Pair& p : pairs) {
    if (ensembles && p.kind == "run") continue;
    std::printf("  %s vs %s: d_peak_sin_phi %+.4g, d_eps_a_peak %+.4g, rms_d_sin_phi %.4g, d_dilation(%.3g) %+.4g, "
                "d_phi_res %+.3g deg: %s\n",
                p.a.c_str(), p.b.c_str(), p.metric("d_sin_phi_peak"), p.metric("d_eps_a_at_peak"), p.metric("rms_d_sin_phi"),
                p.dil_strain, p.metric("d_dilation"), p.metric("d_phi_residual_deg"), verdict(p).c_str());
    for (const Check& c : p.checks)
      if (!c.pass) std::printf("    FAIL %s: %.4g vs limit %.4g\n", c.key.c_str(), c.value, c.limit);
  }
  if (tol.given) std::printf("%s\n", all_pass ? "PASS" : "FAIL");
  return tol.given && !all_pass ? 1 : 0;
}

}  // namespace

void register_compare_command(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* c = app.add_subcommand(
      "compare", "compare the shear stage of two or more runs (native/YADE/LIGGGHTS): tables, overlay plots, tolerances");
  c->add_option("runs", args->runs, "run directories (series.csv, summary.json); LABEL=DIR sets the engine label")
      ->required()
      ->expected(2, -1);
  c->add_option("--tolerance", args->tolerance, "tolerance file (TOML: [tolerance], [compare]); exit 1 when one fails");
  c->add_option("--out", args->out, "output directory (runs.csv, pairs.csv, curves.csv, compare.md, PNGs)");
  c->add_flag("--reference", args->reference, "compare the first run (or engine) against each other instead of every pair");
  c->add_option("--max-strain", args->max_strain, "compare up to this eps_a at most");
  c->add_option("--points", args->points, "grid points on the common eps_a range (default 201)");
  c->add_flag("--ensembles", args->ensembles,
              "runs with the same engine label are seeds of one ensemble: compare mean curves against the band");
  c->add_flag("--no-plot", args->no_plot, "tables only, no PNGs");
  c->add_option("--python", args->python, "interpreter with matplotlib for the plots");
  c->add_option("--plot-script", args->plot_script, "plot script (default validation/plot_compare.py of the source tree)");
  c->callback([args] {
    int rc = 0;
    guarded([&] { rc = run_compare(*args); }, 2);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace clump2d
