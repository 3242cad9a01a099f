#include "core/runner.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/engine.hpp"
#include "core/input_error.hpp"
#include "core/parallel.hpp"
#include "core/observables.hpp"
#include "core/spatial_order.hpp"
#include "core/state_io.hpp"
#include "core/vtk_writer.hpp"
#include "shapes/assembly.hpp"

namespace clump2d {

namespace {
// 3.4e-07, not std::to_string's 0.000000.
std::string format_seconds(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", t);
  return b;
}
}  // namespace

namespace {

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig); }

const char* kColumns =
    "step,time,stage,eps_xx,eps_yy,eps_a,eps_v,sxx,syy,sxy,p,q,sin_phi,sxx_wall,syy_wall,coordination,unbalanced,"
    "kinetic,solid_fraction,elastic,boundary_work,gravity_work,friction_dissipation,viscous_dissipation,"
    "local_damping_dissipation,dashpot_dissipation,energy_error,dt,max_overlap_ratio";

const char* kUnits = R"JSON({
  "step": "-", "time": "s", "stage": "name of the protocol stage",
  "eps_xx": "- (logarithmic, compression positive, from the reference size)", "eps_yy": "-",
  "eps_a": "- (axial = y, compression positive)", "eps_v": "- ((A - A_ref)/A_ref, dilation positive)",
  "sxx": "Pa (Love-Weber, grain-centroid branch vectors, compression positive)", "syy": "Pa", "sxy": "Pa",
  "p": "Pa ((s1+s3)/2)", "q": "Pa ((s1-s3)/2)", "sin_phi": "- (q/p)",
  "sxx_wall": "Pa (mean wall force of the left/right pair / length, wall box only)", "syy_wall": "Pa (bottom/top)",
  "coordination": "- (grain-grain contacts per grain)", "unbalanced": "- (mean net force / mean contact force)",
  "kinetic": "J/m (per unit thickness; fluctuation)", "solid_fraction": "-", "elastic": "J/m",
  "boundary_work": "J/m (cumulative)", "gravity_work": "J/m", "friction_dissipation": "J/m",
  "viscous_dissipation": "J/m", "local_damping_dissipation": "J/m", "dashpot_dissipation": "J/m",
  "energy_error": "- ((initial + work in - stored - dissipated) / max(initial + work in, stored + dissipated))",
  "dt": "s", "max_overlap_ratio": "- (largest overlap / smaller radius this step)"
})JSON";

struct Row {
  long long step;
  double eps_a, eps_v, sin_phi;
  std::string stage;
};

double energy_error(const Scene& s, double kinetic) {
  const EnergyLedger& e = s.energy;
  const double in = e.initial + e.boundary_work + e.gravity_work;
  // After a step, the integrator's time-centred kinetic energy (at the time of elastic_energy).
  if (s.step > 0) kinetic = s.kinetic_centred;
  const double out = s.elastic_energy + kinetic + e.friction_dissipation + e.viscous_dissipation +
                     e.local_damping_dissipation + e.dashpot_dissipation;
  const double scale = std::max({std::fabs(in), std::fabs(out), 1e-300});
  return (in - out) / scale;
}

// Energy growth an unstable integration shows long before anything turns non-finite: the energy
// stored in the grains (kinetic + elastic) can never exceed what was put in (initial + boundary work
// + gravity work, all counted as magnitudes so that a wall moving out cannot hide growth); a factor
// 10 above it, plus a floor of one contact at 0.1 % overlap of the smallest element (so a scene at
// rest with nothing put in is not flagged by roundoff), is growth no dissipation-free error makes.
// An overlap deeper than the smaller element's radius means an element has passed through another.
// Returns "" when the state is sound.
std::string blow_up_reason(const Scene& s, double kinetic) {
  const EnergyLedger& e = s.energy;
  if (s.step > 0) kinetic = s.kinetic_centred;
  double r_min = std::numeric_limits<double>::infinity();
  for (double r : s.elements.radius) r_min = std::min(r_min, r);
  const double floor = 0.5 * s.stiffness.kn * (1e-3 * r_min) * (1e-3 * r_min);
  const double in = std::fabs(e.initial) + std::fabs(e.boundary_work) + std::fabs(e.gravity_work);
  const double stored = kinetic + s.elastic_energy;
  char buf[320];
  if (stored > 10.0 * in + floor) {
    std::snprintf(buf, sizeof buf,
                  "kinetic + elastic energy %.4g J/m exceeds 10 x the energy put in (initial + boundary work + gravity "
                  "work = %.4g J/m)",
                  stored, in);
    return buf;
  }
  if (s.max_overlap_ratio > 1.0) {
    std::snprintf(buf, sizeof buf, "an overlap of %.4g x the smaller element radius (max_overlap_ratio > 1)",
                  s.max_overlap_ratio);
    return buf;
  }
  return "";
}

std::string format_row(const Scene& s, const Observation& o) {
  char buf[1024];
  const EnergyLedger& e = s.energy;
  std::snprintf(buf, sizeof buf,
                "%lld,%.10g,%s,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.6g,%.6g,%.10g,%.8g,"
                "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.6g,%.6g,%.6g\n",
                static_cast<long long>(s.step), s.time, s.stage.c_str(), o.eps_xx, o.eps_yy, o.eps_a, o.eps_v, o.sxx,
                o.syy, o.sxy, o.p, o.q, o.sin_phi, o.sxx_wall, o.syy_wall, o.coordination, o.unbalanced, o.kinetic,
                o.solid_fraction, s.elastic_energy, e.boundary_work, e.gravity_work, e.friction_dissipation,
                e.viscous_dissipation, e.local_damping_dissipation, e.dashpot_dissipation, energy_error(s, o.kinetic),
                s.dt, s.max_overlap_ratio);
  return buf;
}

// Peak, dilation at 18 % and residual from the shear-stage rows, so the summary always agrees
// with the series it sits beside.
void biaxial_results(const std::vector<Row>& rows, nlohmann::ordered_json& j) {
  std::vector<const Row*> shear;
  for (const Row& r : rows)
    if (r.stage == "shear") shear.push_back(&r);
  if (shear.empty()) return;
  const Row* peak = shear.front();
  for (const Row* r : shear)
    if (r->sin_phi > peak->sin_phi) peak = r;
  const double rad2deg = 180.0 / M_PI;
  j["sin_phi_max"] = peak->sin_phi;
  j["phi_max_deg"] = std::asin(std::clamp(peak->sin_phi, -1.0, 1.0)) * rad2deg;
  j["eps_a_at_peak"] = peak->eps_a;
  // Dilation at eps_a = 18 %: linear interpolation between the bracketing rows.
  j["dilation_at_18"] = nullptr;
  for (std::size_t i = 1; i < shear.size(); ++i) {
    const Row *a = shear[i - 1], *b = shear[i];
    if (a->eps_a <= 0.18 && b->eps_a >= 0.18 && b->eps_a > a->eps_a) {
      const double w = (0.18 - a->eps_a) / (b->eps_a - a->eps_a);
      j["dilation_at_18"] = a->eps_v + w * (b->eps_v - a->eps_v);
      break;
    }
  }
  // Residual: mean sin(phi) over the last 2 % of axial strain.
  const double last = shear.back()->eps_a;
  double sum = 0.0;
  int n = 0;
  for (const Row* r : shear)
    if (r->eps_a >= last - 0.02) {
      sum += r->sin_phi;
      ++n;
    }
  j["phi_residual_deg"] = n ? std::asin(std::clamp(sum / n, -1.0, 1.0)) * rad2deg : 0.0;
  j["eps_a_final"] = last;
  j["eps_v_final"] = shear.back()->eps_v;
}

class Progress {
 public:
  Progress(long long total, int mode, long long interval, bool quiet)
      : total_(total), bar_(mode == 1 || (mode < 0 && ::isatty(STDERR_FILENO))), interval_(interval), quiet_(quiet) {
    start_ = std::chrono::steady_clock::now();
    if (interval_ <= 0) interval_ = std::max<long long>(1, total / 10);
  }
  void update(long long step, const std::string& stage) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double frac = total_ > 0 ? static_cast<double>(step) / static_cast<double>(total_) : 1.0;
    const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
    if (bar_) {
      if (std::chrono::duration<double>(now - last_).count() < 0.2 && step < total_) return;
      last_ = now;
      const int width = 30, filled = static_cast<int>(frac * width);
      std::fprintf(stderr, "\r[%s%s] %5.1f%% step %lld/%lld %-12s ETA %6.0fs", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), 100 * frac, step, total_, stage.c_str(), eta);
    } else if (step % interval_ == 0 || step == total_) {
      std::fprintf(stderr, "step %lld/%lld (%.0f%%) stage %s, elapsed %.1f s, ETA %.0f s\n", step, total_, 100 * frac,
                   stage.c_str(), elapsed, eta);
    }
  }
  void finish() {
    if (bar_ && !quiet_) std::fprintf(stderr, "\n");
  }

 private:
  long long total_;
  bool bar_;
  long long interval_;
  bool quiet_;
  std::chrono::steady_clock::time_point start_, last_;
};

void write_snapshot(const Scene& s, const std::filesystem::path& dir, const std::string& tag) {
  write_vtk_snapshot(s, dir / ("snapshot_" + tag + ".vtk"));
  save_state_file(s, dir / ("state_" + tag + ".state"));
}

}  // namespace

void setup_engines(Scene& scene) {
  for (auto& e : scene.engines) e->setup(scene);
  if (!(scene.dt > 0.0) || !std::isfinite(scene.dt)) throw std::runtime_error("timestep is not positive after setup");
  if (scene.step == 0) scene.energy.initial = scene.kinetic_energy() + scene.elastic_energy;
  double w, h;
  if (scene.strain_reference.x <= 0.0 && domain_size(scene, w, h)) scene.strain_reference = {w, h};
}

void advance(Scene& scene, long long steps) {
  for (long long i = 0; i < steps && !scene.stop_requested; ++i) {
    scene.reset_forces();
    for (auto& e : scene.engines) e->step(scene);
    ++scene.step;
    scene.time += scene.dt;
  }
}

RunResult run_scene(LoadedScene& loaded, const RunOptions& opt) {
  Scene& s = loaded.scene;
  const SceneSettings& set = loaded.settings;
  namespace fs = std::filesystem;
  fs::create_directories(opt.out_dir);
  const fs::path partial = opt.out_dir / ".series.csv.partial";
  const fs::path checkpoint = opt.out_dir / "checkpoint.state";

  if (opt.from_state) {
    load_state_file(s, *opt.from_state, false);
    // The scene's grain order applies to the loaded grains too (the state keeps the numbering of
    // the run that wrote it). A resumed run's checkpoint is already in this run's order.
    if (set.spatial_grain_order) order_grains_spatially(s);
  } else if (loaded.assembly && !opt.resume) {
    write_assembly_csv(*loaded.assembly, opt.out_dir / "assembly.csv");
  }
  setup_engines(s);

  std::vector<Row> rows;
  std::string series;
  if (opt.resume) {
    if (!fs::exists(checkpoint)) throw InputError(checkpoint.string(), "", "no checkpoint to resume from");
    load_state_file(s, checkpoint, true);
    s.pairs_valid = true;
    // Keep the series rows written up to the checkpoint, drop any written after it.
    std::ifstream in(partial);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string field;
      std::vector<std::string> f;
      while (std::getline(ls, field, ',')) f.push_back(field);
      if (f.size() < 7) continue;
      const long long st = std::stoll(f[0]);
      if (st > s.step) break;
      series += line + "\n";
      rows.push_back({st, std::stod(f[5]), std::stod(f[6]), std::stod(f[12]), f[2]});
    }
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  const long long first_step = s.step;
  Progress progress(s.max_steps, opt.progress, set.progress_interval, opt.quiet);
  std::vector<long long> scratch;
  std::ofstream series_out;
  auto open_series = [&]() {
    series_out.open(partial, std::ios::trunc);
    series_out << kColumns << "\n" << series;
    series_out.flush();
  };
  open_series();
  auto record = [&]() {
    const Observation o = observe(s, scratch);
    const std::string row = format_row(s, o);
    series_out << row;
    rows.push_back({static_cast<long long>(s.step), o.eps_a, o.eps_v, o.sin_phi, s.stage});
    return o;
  };
  if (!opt.resume) record();

  RunResult result;
  int last_stage = s.stage_index;
  std::string last_stage_name = s.stage;
  while (s.step < s.max_steps && !s.stop_requested) {
    s.reset_forces();
    for (auto& e : s.engines) e->step(s);
    ++s.step;
    s.time += s.dt;
    if (s.stage_index != last_stage) {
      if (set.snapshots) write_snapshot(s, opt.out_dir, std::to_string(last_stage) + "_" + last_stage_name);
      last_stage = s.stage_index;
      last_stage_name = s.stage;
    }
    if (s.step % set.output_interval == 0 || s.stop_requested) {
      const Observation o = record();
      if (!std::isfinite(o.kinetic) || !std::isfinite(s.elastic_energy)) {
        result.exit_code = 3;
        result.message = "numerical blow-up at step " + std::to_string(s.step) +
                         " (non-finite energy): the timestep is too large for the stiffness and masses";
        break;
      }
      if (const std::string why = blow_up_reason(s, o.kinetic); !why.empty()) {
        result.exit_code = 3;
        result.message = "numerical blow-up at step " + std::to_string(s.step) + ": " + why +
                         "; the timestep is too large for the stiffness and masses (dt = " + format_seconds(s.dt) +
                         " s); no results written";
        break;
      }
    }
    if (set.checkpoint_interval > 0 && s.step % set.checkpoint_interval == 0) {
      series_out.flush();
      save_state_file(s, checkpoint);
    }
    progress.update(s.step, s.stage);
    if (g_signal.load() != 0) {
      series_out.flush();
      save_state_file(s, checkpoint);
      progress.finish();
      result.exit_code = 130;
      result.message = "interrupted at step " + std::to_string(s.step) + "; checkpoint written to " + checkpoint.string() +
                       " (continue with --resume)";
      return result;
    }
  }
  progress.finish();
  series_out.close();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (result.exit_code != 0) {
    fs::remove(partial);
    return result;
  }
  if (set.snapshots) write_snapshot(s, opt.out_dir, std::to_string(s.stage_index) + "_" + s.stage);
  fs::rename(partial, opt.out_dir / "series.csv");
  write_file_atomic(opt.out_dir / "series.columns.json", kUnits);

  nlohmann::ordered_json j;
  j["scene"] = set.name;
  j["scene_file"] = s.scene_file;
  j["case_sha256"] = s.scene_hash;
  j["seed"] = s.seed;
  j["version"] = CLUMP2D_VERSION;
  j["steps"] = s.step;
  j["time_s"] = s.time;
  j["dt_s"] = s.dt;
  // Timings are not part of the reproducible record (issue 9: summary.json is byte-identical to an
  // uninterrupted run's, on any thread count): they go to timing.json beside it.
  j["timing"] = "timing.json";
  j["grains"] = s.grains.size();
  j["elements"] = s.elements.size();
  j["stop_reason"] = s.stop_reason.empty() ? "step limit" : s.stop_reason;
  j["pipeline"] = loaded.pipeline;
  if (!s.grain_type_names.empty()) j["grain_types"] = s.grain_type_names;
  const EnergyLedger& e = s.energy;
  j["energy"] = {{"boundary_work", e.boundary_work},
                 {"gravity_work", e.gravity_work},
                 {"elastic", s.elastic_energy},
                 {"kinetic", s.kinetic_energy()},
                 {"friction_dissipation", e.friction_dissipation},
                 {"viscous_dissipation", e.viscous_dissipation},
                 {"local_damping_dissipation", e.local_damping_dissipation},
                 {"dashpot_dissipation", e.dashpot_dissipation}};
  biaxial_results(rows, j);
  for (const auto& eng : s.engines) {
    const std::string extra = eng->summary_json();
    if (extra.empty()) continue;
    const auto parsed = nlohmann::ordered_json::parse(extra);
    for (auto it = parsed.begin(); it != parsed.end(); ++it) j[it.key()] = it.value();
  }
  write_file_atomic(opt.out_dir / "summary.json", j.dump(2) + "\n");
  {
    const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    const long long stepped = s.step - first_step;
    nlohmann::ordered_json t;
    t["wall_time_s"] = wall;  // this process only: a resumed run counts from its restart
    t["cpu_time_s"] = cpu;    // all threads of this process
    t["threads"] = step_threads();
    t["resumed"] = opt.resume;
    t["steps_this_process"] = stepped;
    t["ns_per_element_step_wall"] =
        stepped > 0 && s.elements.size() > 0 ? 1e9 * wall / (static_cast<double>(stepped) * static_cast<double>(s.elements.size())) : 0.0;
    write_file_atomic(opt.out_dir / "timing.json", t.dump(2) + "\n");
  }
  fs::remove(checkpoint);

  std::ostringstream msg;
  msg.precision(4);
  msg << set.name << ": " << s.step << " steps, " << s.grains.size() << " grains, " << s.elements.size()
      << " elements, wall " << wall << " s";
  if (j.contains("phi_max_deg")) {
    msg << "; phi_max " << j["phi_max_deg"].get<double>() << " deg";
    if (!j["dilation_at_18"].is_null()) msg << ", dilation at 18% " << 100 * j["dilation_at_18"].get<double>() << " %";
  }
  msg << "; outputs in " << opt.out_dir.string();
  result.message = msg.str();
  return result;
}

}  // namespace clump2d
