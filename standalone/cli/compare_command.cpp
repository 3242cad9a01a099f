#include "cli/compare_command.hpp"

#include "cli/cli_errors.hpp"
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

#include "core/data_dir.hpp"
#include "core/input_error.hpp"
#include "core/state_io.hpp"

namespace clump2d {

namespace {

namespace fs = std::filesystem;
using namespace compare;

struct CompareArgs {
  std::vector<std::string> runs;
  std::string tolerance, out = "compare", python = "/usr/bin/python3.11", plot_script;
  bool reference = false, no_plot = false, ensembles = false, allow_invalid = false;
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
  // A run whose summary says it is not a result (a stage missed its criterion) is refused, or,
  // with --allow-invalid, compared under a name that says so in every table and plot.
  for (Run& r : runs) {
    if (r.valid) continue;
    if (!args.allow_invalid)
      throw InputError(r.dir, "valid",
                       "summary.json says the run is not valid (" + r.invalid_reasons +
                           "); --allow-invalid compares it anyway, marked INVALID");
    std::fprintf(stderr, "compare: WARNING: %s is INVALID (%s)\n", r.dir.c_str(), r.invalid_reasons.c_str());
  }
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
    for (Run& r : runs)
      if (!r.valid) r.name += " [INVALID]";
  }
  // Runs at another sigma3 or boundary are compared all the same (that can be the question asked),
  // but never silently: on stderr, in compare.md and compare.json.
  const std::vector<std::string> warnings = condition_warnings(runs);
  for (const std::string& w : warnings) std::fprintf(stderr, "compare: WARNING: %s\n", w.c_str());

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
      ms /= static_cast<double>(n);
      mv /= static_cast<double>(n);
      g.mean.s[i] = ms;
      g.mean.v[i] = mv;
      if (n > 1) {
        double qs = 0, qv = 0;
        for (std::size_t m : g.members) {
          qs += std::pow(interp(runs[m].c, runs[m].c.s, grid[i]) - ms, 2);
          qv += std::pow(interp(runs[m].c, runs[m].c.v, grid[i]) - mv, 2);
        }
        g.sd_s[i] = std::sqrt(qs / static_cast<double>(n - 1));
        g.sd_v[i] = std::sqrt(qv / static_cast<double>(n - 1));
      }
    }
    std::vector<Scalars> sc;
    for (std::size_t m : g.members) sc.push_back(scalars(runs[m].c, glo, ghi, gdil, set.residual_window));
    for (const char* k : scalar_keys) {
      double mean = 0, q = 0;
      for (const Scalars& s : sc) mean += scalar_value(s, k);
      mean /= static_cast<double>(n);
      for (const Scalars& s : sc) q += std::pow(scalar_value(s, k) - mean, 2);
      g.avg[k] = mean;
      g.sd[k] = n > 1 ? std::sqrt(q / static_cast<double>(n - 1)) : 0.0;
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
        // The scalars of an ensemble are its members' means, not its mean curve's: members that
        // peak at different strains have a mean curve whose peak lies below their mean peak, so a
        // single run would read high against it (validation/README_compare.md). The curve metrics
        // (RMS, max, bands) stay on the mean curves.
        const std::map<std::string, std::pair<const char*, bool>> member_scalar = {
            {"sin_phi_peak_a", {"sin_phi_max", false}}, {"sin_phi_peak_b", {"sin_phi_max", true}},
            {"dilation_a", {"dilation", false}},        {"dilation_b", {"dilation", true}}};
        const std::map<std::string, const char*> member_difference = {
            {"d_sin_phi_peak", "sin_phi_max"}, {"d_phi_max_deg", "phi_max_deg"}, {"d_eps_a_at_peak", "eps_a_at_peak"},
            {"d_dilation", "dilation"},        {"d_phi_residual_deg", "phi_residual_deg"}};
        for (auto& [name, value] : p.metrics) {
          if (const auto it = member_scalar.find(name); it != member_scalar.end())
            value = (it->second.second ? B : A).avg.at(it->second.first);
          else if (const auto d = member_difference.find(name); d != member_difference.end())
            value = B.avg.at(d->second) - A.avg.at(d->second);
        }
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
  j["warnings"] = warnings;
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
    if (script.empty()) script = data_path("validation/plot_compare.py").string();
    if (script.empty()) script = "validation/plot_compare.py (no data directory: " + data_dir_text() + ")";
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
  for (const std::string& w : warnings) md << "**WARNING: " << w << ".**\n\n";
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
  c->add_flag("--allow-invalid", args->allow_invalid,
              "compare runs whose summary.json says \"valid\": false (refused otherwise); they are marked INVALID");
  c->add_option("--python", args->python, "interpreter with matplotlib for the plots");
  c->add_option("--plot-script", args->plot_script, "plot script (default validation/plot_compare.py of the source tree)");
  c->callback([args] {
    int rc = 0;
    guarded([&] { rc = run_compare(*args); }, 2);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace clump2d
