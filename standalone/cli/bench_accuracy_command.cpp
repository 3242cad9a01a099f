// clump2d bench accuracy: what shape fidelity and timestep buy, against what they cost.
//
// Fidelity ladder: for each series the same loose assembly (same centroids, orientations and sizes:
// `from` one high-angular assembly, paper section 4) is decomposed with a circle budget of 1, 2, 4,
// ... circles per grain (max_circles, with a fidelity knob tight enough that the budget binds), then
// run through biaxial_protocol (compact, equilibrate, consolidate at sigma0, shear to
// --shear-strain). Per rung: shape error (area ratio, Hausdorff / d_eq, Wadell roundness error of
// the clump outline against the grain outline), critical timestep, CPU per step and per % axial
// strain of the shear stage, phi_max and the dilation at the largest strain. Pure discs (series
// disc, one circle of the same d_eq) are the baseline. Timestep ladder: one rung sheared from the
// same consolidated state at several safety factors: energy-balance error (series.csv ledger),
// phi_max change, cost.
//
// Every case's result is cached under --work (results/<case>.json), so an interrupted ladder resumes
// and several processes (different --series) can fill the cache in parallel; the tables are written
// from the cache (--out DIR: accuracy_fidelity.csv, accuracy_timestep.csv, accuracy_tables.md, and
// accuracy.png through validation/plot_accuracy.py with --plot).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/prepared_state.hpp"
#include "bench_command.hpp"
#include "cli/cli_errors.hpp"
#include "core/output_target.hpp"
#include "core/csv.hpp"
#include "core/data_dir.hpp"
#include "core/state_io.hpp"
#include "geometry/disc_union.hpp"
#include "run/runner.hpp"
#include "shapes/assembly.hpp"
#include "shapes/shape_metrics.hpp"

namespace clump2d {

namespace {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

struct AccuracyArgs {
  std::vector<std::string> series{"high", "medium", "round"};
  int grains = 120;
  std::vector<int> rungs{1, 2, 4, 8, 16, 32, 64};
  double knob_fidelity = 0.01;    // tight: the circle budget binds on every rung
  double knob_min_radius = 0.01;
  double shear_strain = 0.10;
  double shear_rate = 1.0;        // 1/s; I = rate d sqrt(rho/sigma0) ~ 8e-4 for d = 17 mm
  std::vector<double> safeties{0.1, 0.25, 0.5, 0.75, 1.0};
  std::string safety_series = "high";
  int safety_rung = 8;
  bool no_disc = false, no_fidelity = false, no_timestep = false, plot = false, no_run = false;
  long long output_interval = 200;
  int threads = 1;
  std::string work = "bench_accuracy";
  std::string out;
  std::string python = "/usr/bin/python3.11";
};

// Grain-weighted shape errors of an assembly's decomposition against its outlines.
json shape_errors(const Assembly& a) {
  std::vector<int> count(a.types.size(), 0);
  for (const PlacedGrain& g : a.grains) ++count[static_cast<std::size_t>(g.type)];
  double n = 0, circles = 0, area = 0, haus = 0, haus_max = 0, rerr = 0, ro = 0, rc = 0;
  bool outlines = true;
  for (std::size_t t = 0; t < a.types.size(); ++t) {
    if (count[t] == 0) continue;
    const GrainType& ty = a.types[t];
    const double w = count[t];
    n += w;
    circles += w * static_cast<double>(ty.circles.size());
    if (ty.outline.size() < 3) {
      outlines = false;
      continue;
    }
    const ShapeMetrics mo = measure_shape(ty.outline);
    const ShapeMetrics mc = measure_shape(clump_boundary_ring(ty.circles, ty.equivalent_diameter));
    area += w * ty.report.area_ratio;
    haus += w * ty.report.hausdorff;
    haus_max = std::max(haus_max, ty.report.hausdorff);
    rerr += w * std::fabs(mc.roundness - mo.roundness);
    ro += w * mo.roundness;
    rc += w * mc.roundness;
  }
  json j;
  j["circles_per_grain"] = circles / n;
  if (outlines) {
    j["area_ratio"] = area / n;
    j["hausdorff_rel"] = haus / n;
    j["hausdorff_rel_max"] = haus_max;
    j["roundness_outline"] = ro / n;
    j["roundness_clump"] = rc / n;
    j["roundness_error"] = rerr / n;
  }
  return j;
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// energy_error over the shear rows of series.csv: final value and largest magnitude.
void energy_columns(const fs::path& series_csv, double& final_err, double& max_abs) {
  std::ifstream in(series_csv);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = split_csv_line(line);
  const auto col = static_cast<std::size_t>(std::find(head.begin(), head.end(), "energy_error") - head.begin());
  final_err = max_abs = 0.0;
  while (std::getline(in, line)) {
    const std::vector<std::string> v = split_csv_line(line);
    if (v.size() <= col || v[2] != "shear") continue;
    final_err = std::stod(v[col]);
    max_abs = std::max(max_abs, std::fabs(final_err));
  }
}

// Peak of sin(phi) averaged over a window of +-half_window of axial strain (the shear rows of
// series.csv), in degrees: the raw peak of a small assembly is one force-chain event; the smoothed
// one is less sensitive to where exactly that event falls. NaN when the file is missing.
double smoothed_phi_max(const fs::path& series_csv, double half_window) {
  std::ifstream in(series_csv);
  std::string line;
  if (!std::getline(in, line)) return NAN;
  const std::vector<std::string> head = split_csv_line(line);
  auto index = [&](const char* name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  const std::size_t ce = index("eps_a"), cs = index("sin_phi"), cst = index("stage");
  std::vector<double> e, sp;
  while (std::getline(in, line)) {
    const std::vector<std::string> v = split_csv_line(line);
    if (v.size() <= std::max({ce, cs, cst}) || v[cst] != "shear") continue;
    e.push_back(std::stod(v[ce]));
    sp.push_back(std::stod(v[cs]));
  }
  double best = -1.0;
  std::size_t lo = 0, hi = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    while (hi < e.size() && e[hi] <= e[i] + half_window) sum += sp[hi++];
    while (lo < hi && e[lo] < e[i] - half_window) sum -= sp[lo++];
    if (hi > lo) best = std::max(best, sum / static_cast<double>(hi - lo));
  }
  return best < -0.5 ? NAN : std::asin(std::clamp(best, -1.0, 1.0)) * 180.0 / M_PI;
}

struct Runner {
  const AccuracyArgs& a;
  fs::path cache, runs, results;
  explicit Runner(const AccuracyArgs& args)
      : a(args), cache(fs::path(args.work) / "cache"), runs(fs::path(args.work) / "runs"),
        results(fs::path(args.work) / "results") {
    fs::create_directories(results);
  }

  BenchCase base(const std::string& series, int rung) const {
    BenchCase c;
    c.series = series;
    c.grains = a.grains;
    c.shear_rate = a.shear_rate;
    if (series != "disc") {
      c.max_circles = rung;
      c.fidelity = a.knob_fidelity;
      c.min_radius = a.knob_min_radius;
    }
    return c;
  }

  // Runs (or reads from the cache) one case: prepare, then shear at `safety`. With --no-run a case
  // not in the cache is left out (null).
  json run(const std::string& label, const BenchCase& c, double safety) {
    const fs::path rfile = results / (label + ".json");
    if (fs::exists(rfile)) return read_json(rfile);
    if (a.no_run) return nullptr;
    auto log = [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); };
    const fs::path shape_file = cache / c.key() / "shape.json";
    auto on_assembly = [&](const Assembly& as) {
      fs::create_directories(shape_file.parent_path());
      write_file_atomic(shape_file, shape_errors(as).dump(2) + "\n");
    };
    const fs::path state = prepared_state(c, cache, log, on_assembly);
    if (!fs::exists(shape_file)) {
      LoadedScene l = read_scene_text(bench_scene_toml(c, bench_high_assembly(c, cache), "compact", 0.1, 1000),
                                      "<bench shape>", data_dir());
      on_assembly(*l.assembly);
    }
    const json prep = read_json(cache / c.key() / "prepared.json");
    BenchCase cs = c;
    cs.safety = safety;
    LoadedScene loaded = read_scene_text(shear_scene_toml(cs, a.shear_strain, a.output_interval),
                                         "<bench accuracy " + label + ">", data_dir());
    RunOptions opt;
    opt.out_dir = runs / label;
    opt.from_state = state;
    opt.quiet = true;
    opt.progress = 0;
    std::fprintf(stderr, "bench: shearing %s (%zu grains) at safety %.3g to eps_a = %.3g\n", label.c_str(),
                 static_cast<std::size_t>(prep["grains"].get<long long>()), safety, a.shear_strain);
    const double cpu0 = bench_cpu_seconds();
    const RunResult rr = run_scene(loaded, opt);
    const double cpu = bench_cpu_seconds() - cpu0;
    // Interrupted (SIGINT/SIGTERM): not a result, keep nothing in the cache.
    if (rr.exit_code == 130) throw std::runtime_error("interrupted during " + label + " (" + rr.message + ")");
    json j;
    j["case"] = label;
    j["series"] = c.series;
    j["rung"] = c.series == "disc" ? 1 : c.max_circles;
    j["safety"] = safety;
    j["key"] = c.key();
    j["exit_code"] = rr.exit_code;
    j["message"] = rr.message;
    const json shape = read_json(shape_file);
    for (auto it = shape.begin(); it != shape.end(); ++it) j[it.key()] = it.value();
    j["grains"] = prep["grains"];
    j["elements"] = prep["elements"];
    j["prep_steps"] = prep["steps"];
    j["prep_cpu_s"] = prep["cpu_s"];
    j["prep_solid_fraction"] = prep["solid_fraction"];
    j["prep_coordination"] = prep["coordination"];
    if (rr.exit_code == 0) {
      const json sum = read_json(opt.out_dir / "summary.json");
      const double dt = sum["dt_s"].get<double>();
      const long long steps = sum["steps"].get<long long>();
      j["dt_s"] = dt;
      j["dt_crit_s"] = dt / safety;
      j["shear_steps"] = steps;
      j["shear_cpu_s"] = cpu;
      j["ns_per_step_cpu"] = 1e9 * cpu / static_cast<double>(steps);
      const double eps = sum.value("eps_a_final", 0.0);
      j["eps_a_final"] = eps;
      j["cpu_s_per_pct_strain"] = eps > 0 ? cpu / (100.0 * eps) : 0.0;
      j["phi_max_deg"] = sum.value("phi_max_deg", 0.0);
      j["eps_a_at_peak"] = sum.value("eps_a_at_peak", 0.0);
      j["dilation_final"] = sum.value("eps_v_final", 0.0);
      j["phi_residual_deg"] = sum.value("phi_residual_deg", 0.0);
      j["inertial_number"] = sum.value("inertial_number", 0.0);
      double ef = 0, em = 0;
      energy_columns(opt.out_dir / "series.csv", ef, em);
      j["energy_error_final"] = ef;
      j["energy_error_max_abs"] = em;
    }
    write_file_atomic(rfile, j.dump(2) + "\n");
    std::fprintf(stderr, "bench: %s: %s\n", label.c_str(), rr.message.c_str());
    return j;
  }
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
double num(const json& j, const char* k) { return j.contains(k) && j[k].is_number() ? j[k].get<double>() : NAN; }

void run_accuracy(const AccuracyArgs& a) {
  const int threads = bench_set_threads(a.threads);
  const std::string prov = bench_provenance();
  std::printf("clump2d bench accuracy: %s, %d thread(s)\n", prov.c_str(), threads);
  std::printf("fixed assembly: %d grains (same centroids for every rung and series), sigma0 1 MPa, shear to eps_a = %.3g at %.3g 1/s\n",
              a.grains, a.shear_strain, a.shear_rate);
  std::fflush(stdout);
  Runner r(a);
  std::vector<json> fid, dts;
  auto keep = [](std::vector<json>& v, json j) {
    if (!j.is_null()) v.push_back(std::move(j));
  };
  if (!a.no_disc) keep(fid, r.run("disc", r.base("disc", 1), 0.5));
  if (!a.no_fidelity)
    for (const std::string& s : a.series)
      for (int k : a.rungs) keep(fid, r.run("fid_" + s + "_c" + std::to_string(k), r.base(s, k), 0.5));
  if (!a.no_timestep)
    for (double sf : a.safeties) {
      const std::string label = sf == 0.5 ? "fid_" + a.safety_series + "_c" + std::to_string(a.safety_rung)
                                          : "dt_" + a.safety_series + "_c" + std::to_string(a.safety_rung) + "_s" +
                                                fmt("%g", sf);
      keep(dts, r.run(label, r.base(a.safety_series, a.safety_rung), sf));
    }

  // Smoothed peak (window +-0.25 % of axial strain), from each run's series.csv.
  for (auto* v : {&fid, &dts})
    for (json& j : *v) j["phi_max_smooth_deg"] = smoothed_phi_max(r.runs / j["case"].get<std::string>() / "series.csv", 0.0025);

  // Tables.
  std::ostringstream csv, md, tcsv;
  csv << "series,rung,circles_per_grain,grains,elements,area_ratio,hausdorff_rel,hausdorff_rel_max,roundness_outline,"
         "roundness_clump,roundness_error,dt_crit_s,dt_s,shear_steps,ns_per_step_cpu,cpu_s_per_pct_strain,cost_rel_first,"
         "phi_max_deg,delta_phi_prev_deg,phi_max_smooth_deg,eps_a_final,dilation_final,phi_residual_deg,energy_error_final,"
         "converged_rung\n";
  md << "Fixed assembly: " << a.grains << " grains, sigma0 = 1 MPa, shear to eps_a = " << a.shear_strain << " at "
     << a.shear_rate << " 1/s, safety 0.5, " << threads << " thread(s); " << prov << ".\n\n";
  md << "| series | circles/grain (budget) | area ratio | Hausdorff / d_eq | roundness err | dt_crit (µs) | ns/step (CPU) | "
        "CPU s per % strain | cost vs first | φ_max (°) | Δφ vs previous (°) | φ_max smoothed (°) | φ_residual (°) | "
        "dilation at ε_a,final (%) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::vector<json>> by_series;
  for (const json& j : fid) by_series[j["series"].get<std::string>()].push_back(j);
  std::vector<std::string> order;
  if (!a.no_disc) order.push_back("disc");
  for (const std::string& s : a.series) order.push_back(s);
  std::ostringstream verdicts;
  for (const std::string& s : order) {
    auto& v = by_series[s];
    if (v.empty()) continue;
    // Converged rung: the first whose phi_max every later rung matches within 0.5 degrees.
    // Only distinct decompositions count: once the fidelity knob is met before the budget, larger
    // budgets give the same circles (and, deterministically, the same run), which proves nothing.
    std::vector<std::size_t> distinct;
    for (std::size_t k = 0; k < v.size(); ++k)
      if (distinct.empty() || v[k]["elements"] != v[distinct.back()]["elements"]) distinct.push_back(k);
    auto converged = [&](const char* key) {
      for (std::size_t i = 0; i + 1 < distinct.size(); ++i) {
        bool ok = true;
        for (std::size_t m = i + 1; m < distinct.size(); ++m)
          ok = ok && std::fabs(num(v[distinct[m]], key) - num(v[distinct[i]], key)) <= 0.5;
        if (ok) return static_cast<int>(distinct[i]);
      }
      return -1;
    };
    const int conv = converged("phi_max_deg"), conv_smooth = converged("phi_max_smooth_deg");
    const double first_cost = num(v.front(), "cpu_s_per_pct_strain");
    for (std::size_t k = 0; k < v.size(); ++k) {
      const json& j = v[k];
      const double dphi = k > 0 ? num(j, "phi_max_deg") - num(v[k - 1], "phi_max_deg") : NAN;
      const double rel = num(j, "cpu_s_per_pct_strain") / first_cost;
      const bool mark = static_cast<int>(k) == conv;
      csv << s << "," << j["rung"] << "," << num(j, "circles_per_grain") << "," << j["grains"] << "," << j["elements"]
          << "," << num(j, "area_ratio") << "," << num(j, "hausdorff_rel") << "," << num(j, "hausdorff_rel_max") << ","
          << num(j, "roundness_outline") << "," << num(j, "roundness_clump") << "," << num(j, "roundness_error") << ","
          << num(j, "dt_crit_s") << "," << num(j, "dt_s") << "," << j.value("shear_steps", 0LL) << ","
          << num(j, "ns_per_step_cpu") << "," << num(j, "cpu_s_per_pct_strain") << "," << rel << ","
          << num(j, "phi_max_deg") << "," << dphi << "," << num(j, "phi_max_smooth_deg") << "," << num(j, "eps_a_final") << "," << num(j, "dilation_final") << ","
          << num(j, "phi_residual_deg") << "," << num(j, "energy_error_final") << "," << (mark ? 1 : 0) << "\n";
      auto cell = [](double x, const char* f) { return std::isfinite(x) ? fmt(f, x) : std::string("–"); };
      md << "| " << s << " | " << cell(num(j, "circles_per_grain"), "%.2f") << " (" << (s == "disc" ? std::string("disc")
                                                                                      : std::to_string(j["rung"].get<int>()))
         << ") | " << cell(num(j, "area_ratio"), "%.3f") << " | " << cell(num(j, "hausdorff_rel"), "%.3f") << " | "
         << cell(num(j, "roundness_error"), "%.3f") << " | " << cell(1e6 * num(j, "dt_crit_s"), "%.3g") << " | "
         << cell(num(j, "ns_per_step_cpu"), "%.0f") << " | " << cell(num(j, "cpu_s_per_pct_strain"), "%.3g") << " | "
         << cell(rel, "%.2f×") << " | " << (mark ? "**" : "") << cell(num(j, "phi_max_deg"), "%.2f") << (mark ? "** ◀" : "")
         << " | " << cell(dphi, "%+.2f") << " | " << cell(num(j, "phi_max_smooth_deg"), "%.2f") << " | "
         << cell(num(j, "phi_residual_deg"), "%.2f") << " | " << cell(100 * num(j, "dilation_final"), "%.2f") << " |\n";
    }
    if (s != "disc") {
      if (conv >= 0)
        verdicts << "- " << s << ": φ_max stays within 0.5° of rung " << v[static_cast<std::size_t>(conv)]["rung"]
                 << " (" << fmt("%.2f", num(v[static_cast<std::size_t>(conv)], "circles_per_grain"))
                 << " circles/grain) on every finer rung; that rung costs "
                 << fmt("%.2f", num(v[static_cast<std::size_t>(conv)], "cpu_s_per_pct_strain") / first_cost)
                 << "× the first rung per % of axial strain.\n";
      else
        verdicts << "- " << s << ": φ_max still changes by more than 0.5° between the last two distinct decompositions"
                 << " (not converged within the ladder; the budget stops binding at "
                 << fmt("%.2f", num(v[distinct.back()], "circles_per_grain")) << " circles/grain, rung "
                 << v[distinct.back()]["rung"] << ", whose cost is "
                 << fmt("%.2f", num(v[distinct.back()], "cpu_s_per_pct_strain") / first_cost) << "× the first rung).\n";
      if (conv_smooth >= 0)
        verdicts << "  smoothed φ_max: within 0.5° from rung " << v[static_cast<std::size_t>(conv_smooth)]["rung"] << " ("
                 << fmt("%.2f", num(v[static_cast<std::size_t>(conv_smooth)], "cpu_s_per_pct_strain") / first_cost)
                 << "× the first rung's cost).\n";
      else
        verdicts << "  smoothed φ_max: not within 0.5° either.\n";
    }
  }
  md << "\n" << verdicts.str();

  tcsv << "series,rung,safety,dt_s,dt_crit_s,shear_steps,shear_cpu_s,cpu_s_per_pct_strain,cost_rel_ref,energy_error_final,"
          "energy_error_max_abs,phi_max_deg,delta_phi_vs_smallest_deg,phi_max_smooth_deg,dilation_final,exit_code\n";
  if (!dts.empty()) {
    md << "\nTimestep ladder (" << a.safety_series << ", budget " << a.safety_rung
       << " circles/grain, same consolidated state; reference for Δφ: the smallest safety factor; cost relative to safety 0.5):\n\n"
       << "| safety | dt (µs) | steps | CPU s per % strain | cost vs 0.5 | energy error (final) | max |energy error| | φ_max (°) | Δφ vs smallest (°) | φ_max smoothed (°) | dilation (%) |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    const json* ref = &dts.front();
    const json* half = nullptr;
    for (const json& j : dts) {
      if (num(j, "safety") < num(*ref, "safety")) ref = &j;
      if (num(j, "safety") == 0.5) half = &j;
    }
    for (const json& j : dts) {
      const double rel = half ? num(j, "cpu_s_per_pct_strain") / num(*half, "cpu_s_per_pct_strain") : NAN;
      const double dphi = num(j, "phi_max_deg") - num(*ref, "phi_max_deg");
      tcsv << a.safety_series << "," << a.safety_rung << "," << num(j, "safety") << "," << num(j, "dt_s") << ","
           << num(j, "dt_crit_s") << "," << j.value("shear_steps", 0LL) << "," << num(j, "shear_cpu_s") << ","
           << num(j, "cpu_s_per_pct_strain") << "," << rel << "," << num(j, "energy_error_final") << ","
           << num(j, "energy_error_max_abs") << "," << num(j, "phi_max_deg") << "," << dphi << ","
           << num(j, "phi_max_smooth_deg") << "," << num(j, "dilation_final") << "," << j["exit_code"] << "\n";
      md << "| " << fmt("%g", num(j, "safety")) << " | " << fmt("%.3g", 1e6 * num(j, "dt_s")) << " | "
         << j.value("shear_steps", 0LL) << " | " << fmt("%.3g", num(j, "cpu_s_per_pct_strain")) << " | "
         << fmt("%.2f×", rel) << " | " << fmt("%.2e", num(j, "energy_error_final")) << " | "
         << fmt("%.2e", num(j, "energy_error_max_abs")) << " | " << fmt("%.2f", num(j, "phi_max_deg")) << " | "
         << fmt("%+.2f", dphi) << " | " << fmt("%.2f", num(j, "phi_max_smooth_deg")) << " | "
         << fmt("%.2f", 100 * num(j, "dilation_final")) << " |\n";
    }
  }
  std::cout << "\n" << md.str();
  if (a.out.empty()) return;
  const fs::path out = a.out;
  write_file_atomic(out / "accuracy_fidelity.csv", csv.str());
  if (!dts.empty()) write_file_atomic(out / "accuracy_timestep.csv", tcsv.str());
  write_file_atomic(out / "accuracy_tables.md", md.str());
  std::printf("wrote %s/accuracy_fidelity.csv, accuracy_timestep.csv, accuracy_tables.md\n", out.string().c_str());
  if (a.plot) {
    const std::string script = data_path("validation/plot_accuracy.py").string();
    std::vector<std::string> argv_s = {a.python, script, out.string()};
    std::vector<char*> argv;
    for (std::string& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    std::fflush(stdout);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    int status = 0;
    if (pid < 0 || ::waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
      std::fprintf(stderr, "bench: plot script failed (%s)\n", script.c_str());
  }
}

}  // namespace

void register_bench_accuracy(CLI::App& bench) {
  auto a = std::make_shared<AccuracyArgs>();
  CLI::App* ac = bench.add_subcommand("accuracy", "fidelity ladder (circles per grain) and timestep ladder against cost, on one fixed assembly");
  ac->add_option("--series", a->series, "shape series of the fidelity ladder")->delimiter(',');
  ac->add_option("--grains", a->grains, "grains of the fixed assembly");
  ac->add_option("--rungs", a->rungs, "circle budgets per grain (max_circles)")->delimiter(',');
  ac->add_option("--fidelity", a->knob_fidelity, "fidelity knob of the rungs (tight, so the budget binds)");
  ac->add_option("--min-radius", a->knob_min_radius, "min_radius knob of the rungs");
  ac->add_option("--shear-strain", a->shear_strain, "axial strain of the shear stage");
  ac->add_option("--shear-rate", a->shear_rate, "axial strain rate, 1/s");
  ac->add_option("--safeties", a->safeties, "timestep safety factors (of critical)")->delimiter(',');
  ac->add_option("--safety-series", a->safety_series, "series of the timestep ladder");
  ac->add_option("--safety-rung", a->safety_rung, "circle budget of the timestep ladder");
  ac->add_flag("--no-disc", a->no_disc, "skip the pure-disc baseline");
  ac->add_flag("--no-fidelity", a->no_fidelity, "skip the fidelity ladder");
  ac->add_flag("--no-timestep", a->no_timestep, "skip the timestep ladder");
  ac->add_flag("--no-run", a->no_run, "only tabulate the cases already in --work (leave out the others)");
  ac->add_option("--output-interval", a->output_interval, "steps between series rows of the shear runs");
  ac->add_option("--threads", a->threads, "OpenMP threads");
  ac->add_option("--work", a->work, "cache of prepared states, run directories and per-case results (resumable)");
  ac->add_option("--out", a->out, "directory for accuracy_fidelity.csv, accuracy_timestep.csv, accuracy_tables.md");
  ac->add_flag("--plot", a->plot, "also write accuracy.png (validation/plot_accuracy.py)");
  ac->add_option("--python", a->python, "interpreter with matplotlib");
  ac->callback([a] {
    guarded([&] {
      for (const char* f : {"accuracy_fidelity.csv", "accuracy_timestep.csv", "accuracy_tables.md"})
        if (!a->out.empty()) check_output_target(std::filesystem::path(a->out) / f, "", "--out");
      run_accuracy(*a);
    });
  });
}

}  // namespace clump2d
