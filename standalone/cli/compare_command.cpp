#include "cli/compare_command.hpp"

#include "cli/cli_errors.hpp"
#include "cli/compare_curves.hpp"
#include "cli/compare_outputs.hpp"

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
#include "core/output_target.hpp"
#include "core/state_io.hpp"

namespace clump2d {

namespace {

namespace fs = std::filesystem;
using namespace compare;


double scalar_value(const Scalars& s, const std::string& k) {
  if (k == "sin_phi_max") return s.sin_phi_max;
  if (k == "phi_max_deg") return s.phi_max_deg;
  if (k == "eps_a_at_peak") return s.eps_a_at_peak;
  if (k == "dilation") return s.dilation;
  return s.phi_residual_deg;
}

// The runs of the command line, refused or marked when invalid, each with a unique name.
std::vector<Run> load_runs(const CompareArgs& args) {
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
  return runs;
}

// Runs grouped by engine label, in order of first appearance.
std::vector<Group> group_by_label(const std::vector<Run>& runs) {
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
  return groups;
}

// Each group's mean curve and sd on the grid, and the mean and sd of its members' scalars.
void ensemble_statistics(std::vector<Group>& groups, const std::vector<Run>& runs, const std::vector<double>& grid,
                         const Settings& set, double glo, double ghi, double gdil) {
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

}

// One ensemble pair: the mean curves' metrics, the members' mean scalars, the inside-band
// fractions, judged with every limit widened by the band.
Pair ensemble_pair(const Group& A, const Group& B, const Settings& set, const Tolerances& tol,
                   const std::vector<double>& grid, double glo, double ghi) {
  Pair p = compare_curves(A.mean, B.mean, set, glo, ghi);
  p.kind = "ensemble";
  // The scalars of an ensemble are its members' means, not its mean curve's: members that
  // peak at different strains have a mean curve whose peak lies below their mean peak, so a
  // single run would read high against it (validation/README_compare.md). The curve metrics
  // (RMS, max, bands) stay on the mean curves.
  static const std::map<std::string, std::pair<const char*, bool>> member_scalar = {
      {"sin_phi_peak_a", {"sin_phi_max", false}}, {"sin_phi_peak_b", {"sin_phi_max", true}},
      {"dilation_a", {"dilation", false}},        {"dilation_b", {"dilation", true}}};
  static const std::map<std::string, const char*> member_difference = {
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
  return p;
}

// The run pairs and, with ensembles, the ensemble pairs, each judged where it carries the verdict.
std::vector<Pair> compare_pairs(const CompareArgs& args, const Settings& set, const Tolerances& tol,
                                const std::vector<Run>& runs, const std::vector<Group>& groups, bool ensembles,
                                const std::vector<double>& grid, double glo, double ghi) {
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
        pairs.push_back(ensemble_pair(groups[i], groups[j], set, tol, grid, glo, ghi));
      }
  }
  return pairs;
}

// Every file compare writes into --out replaces only a regular file (core/output_target.hpp):
// checked before any run is read, so a node there is an input error (exit 2), not a write
// failure after the work.
void check_compare_outputs(const fs::path& out) {
  for (const char* name : {"runs.csv", "pairs.csv", "groups.csv", "curves.csv", "compare.json", "compare.md",
                           "sin_phi.png", "eps_v.png"})
    check_output_target(out / name, "", "--out");
}

int run_compare(const CompareArgs& args) {
  check_compare_outputs(args.out);
  Settings set;
  Tolerances tol;
  if (!args.tolerance.empty()) read_tolerance_file(args.tolerance, set, tol);
  if (args.points_given) {
    // Bounded like the tolerance file's key: the grid is allocated at this size (an unbounded
    // --points 1000000000 allocated until the OOM killer stopped it).
    if (args.points < kMinGridPoints || args.points > kMaxGridPoints)
      throw InputError("", "--points", std::to_string(args.points) + ": must be an " + grid_points_bound());
    set.points = static_cast<int>(args.points);
  }
  if (args.max_strain > 0) set.max_strain = args.max_strain;
  if (args.runs.size() < 2) throw InputError("", "RUN_DIR", "compare needs at least two run directories");

  std::vector<Run> runs = load_runs(args);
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

  std::vector<Group> groups = group_by_label(runs);
  // Ensembles only on request (--ensembles): runs that share a label are not necessarily the same
  // case (two native runs of different scenes are not seeds of one ensemble). They need two labels
  // at least, one of them with several runs.
  const bool ensembles = args.ensembles && groups.size() > 1 &&
                         std::any_of(groups.begin(), groups.end(), [](const Group& g) { return g.members.size() > 1; });
  if (args.ensembles && !ensembles)
    std::fprintf(stderr, "clump2d compare: --ensembles needs two engine labels and one with several runs; comparing run pairs\n");

  std::vector<double> grid(set.points);
  for (int i = 0; i < set.points; ++i) grid[i] = glo + (ghi - glo) * i / (set.points - 1);

  ensemble_statistics(groups, runs, grid, set, glo, ghi, gdil);
  const std::vector<Pair> pairs = compare_pairs(args, set, tol, runs, groups, ensembles, grid, glo, ghi);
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

  write_tables(out, set, runs, own, groups, pairs, ensembles, grid);
  nlohmann::ordered_json j = comparison_json(args, set, tol, runs, own, groups, pairs, ensembles, warnings, glo, ghi, all_pass);
  const bool plotted = !args.no_plot && plot_comparison(args, out, j);
  j["plots"] = plotted ? nlohmann::ordered_json({"sin_phi.png", "eps_v.png"}) : nlohmann::ordered_json::array();
  write_file_atomic(out / "compare.json", j.dump(2) + "\n");
  write_markdown(out, args, set, tol, runs, own, groups, pairs, ensembles, warnings, glo, ghi, all_pass, plotted);
  print_summary(out, tol, runs, groups, pairs, ensembles, glo, ghi, all_pass);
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
  CLI::Option* points = c->add_option("--points", args->points, "grid points on the common eps_a range (default 201; at most 1000000)");
  c->add_flag("--ensembles", args->ensembles,
              "runs with the same engine label are seeds of one ensemble: compare mean curves against the band");
  c->add_flag("--no-plot", args->no_plot, "tables only, no PNGs");
  c->add_flag("--allow-invalid", args->allow_invalid,
              "compare runs whose summary.json says \"valid\": false (refused otherwise); they are marked INVALID");
  c->add_option("--python", args->python, "interpreter with matplotlib for the plots");
  c->add_option("--plot-script", args->plot_script, "plot script (default validation/plot_compare.py of the source tree)");
  c->callback([args, points] {
    args->points_given = points->count() > 0;
    int rc = 0;
    guarded([&] { rc = run_compare(*args); }, 2);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace clump2d
