#include "cli/compare_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "core/data_dir.hpp"
#include "core/state_io.hpp"

namespace clump2d::compare {

namespace fs = std::filesystem;

std::string verdict(const Pair& p) {
  if (!p.judged) return p.kind == "run" ? "info" : "not checked";
  return p.pass() ? "pass" : "fail";
}

std::string failed_keys(const Pair& p) {
  std::string f;
  for (const Check& c : p.checks)
    if (!c.pass) f += (f.empty() ? "" : " ") + c.key;
  return f;
}

// runs.csv, pairs.csv, groups.csv (ensembles) and curves.csv.
void write_tables(const fs::path& out, const Settings& set, const std::vector<Run>& runs, const std::vector<Scalars>& own,
                  const std::vector<Group>& groups, const std::vector<Pair>& pairs, bool ensembles,
                  const std::vector<double>& grid) {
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
}

// compare.json's content (without "plots").
nlohmann::ordered_json comparison_json(const CompareArgs& args, const Settings& set, const Tolerances& tol,
                                       const std::vector<Run>& runs, const std::vector<Scalars>& own,
                                       const std::vector<Group>& groups, const std::vector<Pair>& pairs, bool ensembles,
                                       const std::vector<std::string>& warnings, double glo, double ghi, bool all_pass) {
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

  return j;
}

// The overlay plots by the plot script (it reads compare.json); true when they were drawn.
bool plot_comparison(const CompareArgs& args, const fs::path& out, const nlohmann::ordered_json& j) {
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
  return plotted;
}

void write_markdown(const fs::path& out, const CompareArgs& args, const Settings& set, const Tolerances& tol,
                    const std::vector<Run>& runs, const std::vector<Scalars>& own, const std::vector<Group>& groups,
                    const std::vector<Pair>& pairs, bool ensembles, const std::vector<std::string>& warnings, double glo,
                    double ghi, bool all_pass, bool plotted) {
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

}

// One line per judged pair on stdout (run pairs too when there are no ensembles), then PASS / FAIL.
void print_summary(const fs::path& out, const Tolerances& tol, const std::vector<Run>& runs,
                   const std::vector<Group>& groups, const std::vector<Pair>& pairs, bool ensembles, double glo,
                   double ghi, bool all_pass) {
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

}

}  // namespace clump2d::compare
