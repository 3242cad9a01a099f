// The curve comparison (compare_curves.hpp): reading runs and tolerance files, resampling, metrics.
#include "cli/compare_curves.hpp"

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

#include "core/csv.hpp"
#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "core/state_io.hpp"

namespace clump2d::compare {

namespace {
namespace fs = std::filesystem;
}  // namespace

std::string valid_list(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string grid_points_bound() {
  return "integer in [" + std::to_string(kMinGridPoints) + ", " + std::to_string(kMaxGridPoints) + "]";
}

void read_tolerance_file(const std::string& path, Settings& set, Tolerances& tol) {
  toml::table t;
  const std::string text = read_input_file(path, "tolerance file", kMaxTextBytes);
  check_toml_key_depth(text, path);
  try {
    t = toml::parse(text, path);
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
        if (x < kMinGridPoints || x > kMaxGridPoints || x != std::floor(x))
          throw InputError(path, full, grid_points_bound());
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

std::vector<std::array<double, 3>> read_shear_rows(const std::string& path) {
  const std::string text = read_input_file(path, "series file", kMaxTextBytes);
  // Every writer ends each row with a newline: a last row without one was cut (a killed run, a
  // full disk, a copy that stopped), and its last number may be a prefix of the one written.
  if (!text.empty() && text.back() != '\n')
    throw InputError(path, "", "the last row has no end of line: the file was cut mid-row (truncated)");
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw InputError(path, "", "empty file");
  const auto header = split_csv_line(line);
  auto col = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw InputError(path, name, "column missing from the header");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t ci_stage = col("stage"), ci_x = col("eps_a"), ci_v = col("eps_v"), ci_s = col("sin_phi");
  std::vector<std::array<double, 3>> pts;
  for (long long row = 2; std::getline(in, line); ++row) {
    if (line.empty() || line == "\r") continue;
    const auto f = split_csv_line(line);
    // A row with fewer or more fields than the header is cut or malformed: skipping it would drop
    // a sample silently, reading it would take a number from another column.
    if (f.size() != header.size())
      throw InputError(path, "line " + std::to_string(row),
                       "has " + std::to_string(f.size()) + " fields, the header " + std::to_string(header.size()) +
                           " (a row cut or malformed)");
    if (f[ci_stage] != "shear") continue;
    double x = 0.0, s = 0.0, v = 0.0;
    const std::pair<const char*, double*> fields[] = {{"eps_a", &x}, {"sin_phi", &s}, {"eps_v", &v}};
    const std::size_t index[] = {ci_x, ci_s, ci_v};
    bool finite = true;
    for (std::size_t k = 0; k < 3; ++k) {
      const std::string& text_value = f[index[k]];
      if (parse_double(text_value, *fields[k].second)) continue;
      // nan / inf are how the writers say "no value" (a LIGGGHTS row before the stress exists):
      // skipped. Text that is no number at all is a broken file.
      char* end = nullptr;
      (void)std::strtod(text_value.c_str(), &end);
      if (text_value.empty() || *end != '\0')
        throw InputError(path, "line " + std::to_string(row),
                         std::string(fields[k].first) + " '" + text_value + "' is not a number");
      finite = false;
    }
    if (finite) pts.push_back({x, s, v});
  }
  return pts;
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
  if (std::error_code ec; !fs::is_directory(dir, ec)) throw InputError(dir, "", "is not a run directory");
  if (!fs::exists(series) && fs::exists(fs::path(dir) / "failure.json"))
    throw InputError((fs::path(dir) / "failure.json").string(), "",
                     "the run failed numerically and has no results (series.failed.csv holds its rows for diagnosis)");
  // Every engine's route writes summary.json last, once its series is complete: a directory
  // without one is a run that did not finish (killed, a failed write), whose series may stop
  // anywhere, or not a run at all.
  nlohmann::json summary;
  const fs::path sp = fs::path(dir) / "summary.json";
  if (std::error_code ec; !fs::exists(sp, ec))
    throw InputError(sp.string(), "", "missing: the run did not finish (every engine writes summary.json last), "
                                      "so its series is not a result");
  {
    const std::string sj = read_input_file(sp, "summary file", kMaxTextBytes);
    try {
      summary = nlohmann::json::parse(sj);
    } catch (const std::exception& e) {
      throw InputError(sp.string(), "", std::string("not valid JSON: ") + e.what());
    }
  }
  if (!summary.is_object()) throw InputError(sp.string(), "", "not a JSON object");
  // "valid" is JSON true or false; anything else ("false" as a string) would read as valid.
  if (summary.contains("valid") && !summary["valid"].is_boolean())
    throw InputError(sp.string(), "valid", "must be true or false (JSON boolean), not " + summary["valid"].dump());
  if (summary.contains("valid") && summary["valid"] == false && summary.contains("final_stage") &&
      summary["final_stage"] != "shear")
    throw InputError(sp.string(), "valid",
                     "the run is not valid and stopped in stage " + summary["final_stage"].get<std::string>() +
                         " (no shear to compare): " + summary["invalid_reasons"].dump());
  std::vector<std::array<double, 3>> pts = read_shear_rows(series.string());
  if (pts.size() < 2)
    throw InputError(series.string(), "stage", "fewer than 2 rows with stage == \"shear\" and finite eps_a, sin_phi, eps_v");
  std::stable_sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
  for (const auto& p : pts) {
    r.c.x.push_back(p[0]);
    r.c.s.push_back(p[1]);
    r.c.v.push_back(p[2]);
  }
  r.label = label.empty() ? engine_label(summary) : label;
  if (summary.contains("valid") && summary["valid"].is_boolean()) r.valid = summary["valid"].get<bool>();
  if (summary.contains("invalid_reasons") && summary["invalid_reasons"].is_array())
    for (const auto& reason : summary["invalid_reasons"])
      if (reason.is_string()) r.invalid_reasons += (r.invalid_reasons.empty() ? "" : "; ") + reason.get<std::string>();
  if (summary.contains("scene") && summary["scene"].is_string()) r.scene = summary["scene"].get<std::string>();
  if (summary.contains("sigma0_Pa") && summary["sigma0_Pa"].is_number()) r.sigma0_pa = summary["sigma0_Pa"].get<double>();
  if (summary.contains("boundary") && summary["boundary"].is_string()) r.boundary = summary["boundary"].get<std::string>();
  fs::path p(dir);
  if (!p.has_filename()) p = p.parent_path();
  r.name = p.filename().string();
  if (r.name.empty() || r.name == ".") r.name = dir;
  std::replace(r.name.begin(), r.name.end(), ',', '_');
  return r;
}

std::vector<std::string> condition_warnings(const std::vector<Run>& runs) {
  std::vector<std::string> out;
  // (condition, value of run i or "" when not recorded); values compared as printed, so sigma3
  // agrees when it agrees to 6 significant digits (the summaries' JSON round-trips exactly anyway).
  auto check = [&](const std::string& what, auto value) {
    std::set<std::string> known;
    std::string list, unknown;
    for (const Run& r : runs) {
      const std::string v = value(r);
      if (v.empty()) {
        unknown += (unknown.empty() ? "" : ", ") + r.name;
        continue;
      }
      known.insert(v);
      list += (list.empty() ? "" : ", ") + r.name + " " + v;
    }
    if (known.size() > 1)
      out.push_back("the runs differ in " + what + ": " + list + (unknown.empty() ? "" : " (not recorded: " + unknown + ")") +
                    "; their curves are not the same test");
  };
  check("sigma3 (summary.json sigma0_Pa)", [](const Run& r) {
    return std::isfinite(r.sigma0_pa) ? fmt(r.sigma0_pa * 1e-6, "%.6g") + " MPa" : std::string();
  });
  check("boundary (summary.json boundary)", [](const Run& r) { return r.boundary; });
  return out;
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

std::string fmt(double x, const char* f) {
  if (std::isnan(x)) return "";
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

std::string md_num(double x, const char* f) {
  const std::string s = fmt(x, f);
  return s.empty() ? "–" : s;
}

}  // namespace clump2d::compare
