#include "bench/prepared_state.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/data_dir.hpp"
#include "core/engine.hpp"
#include "core/grain_fields.hpp"
#include "protocols/observables.hpp"
#include "core/spatial_order.hpp"
#include "core/state_io.hpp"
#include "run/runner.hpp"
#include "shapes/assembly.hpp"

namespace clump2d {

namespace {

std::string num(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

std::filesystem::path bench_high_assembly(const BenchCase& c, const std::filesystem::path& cache_dir) {
  return cache_dir / ("assembly_high_n" + std::to_string(c.grains) + "_seed" + std::to_string(c.seed) + ".csv");
}

std::string BenchCase::key() const {
  std::ostringstream o;
  o.precision(6);
  o << series << "_n" << grains << "_seed" << seed << "_f" << fidelity << "_rmin" << min_radius << "_mc" << max_circles
    // Greedy keys stay as they were, so the states cached before the option are still found.
    << (decomposition == "greedy" ? "" : "_d" + decomposition)
    << "_s" << sigma0 << "_kn" << kn << "_ks" << ks << "_mu" << mu << "_rho" << density << "_" << damping << "_cr"
    << compact_rate << "_cp" << compact_p << "_sf" << safety
    // A state of another format is another cache entry (it could not be read back).
    << "_v" << state_format_version();
  return o.str();
}

std::string bench_engines_toml(const BenchCase& c, const std::string& start_stage, double shear_strain) {
  std::ostringstream o;
  o << "[[engine]]\ntype = \"verlet_collider\"\n\n"
    << "[[engine]]\ntype = \"linear_spring\"\nkn = " << num(c.kn) << "\nks = " << num(c.ks) << "\nmu = " << num(c.mu)
    << "\n\n";
  if (c.damping == "paper") o << "[[engine]]\ntype = \"contact_dashpot\"\nzeta_n = 0.01\nzeta_t = 0.01\n\n";
  o << "[[engine]]\ntype = \"biaxial_protocol\"\nboundary = \"periodic\"\nstart_stage = \"" << start_stage << "\"\n"
    << "compact_rate = " << num(c.compact_rate) << "\ncompact_p = " << num(c.compact_p) << "\n"
    << "equilibrate_unbalanced = 0\nequilibrate_steps = 5000   # a relaxation of 5000 steps\n"
    << "allow_unjammed_equilibrium = true\n"
    << "sigma0 = " << num(c.sigma0) << "\nconsolidate_tolerance = 0.01\nconsolidate_steps = 2000000\n"
    << "shear_rate = " << num(c.shear_rate) << "\nshear_strain = " << num(shear_strain) << "\n\n";
  if (c.damping == "paper") o << "[[engine]]\ntype = \"global_damping\"\nalpha = 5\n\n";
  else if (c.damping == "local") o << "[[engine]]\ntype = \"local_damping\"\nlambda = 0.3\n\n";
  else throw std::invalid_argument("bench: damping must be paper or local, not '" + c.damping + "'");
  o << "[[engine]]\ntype = \"leapfrog\"\n\n"
    << "[[engine]]\ntype = \"critical_timestep\"\nsafety = " << num(c.safety) << "\ninterval = 1000\n";
  return o.str();
}

std::string bench_scene_toml(const BenchCase& c, const std::filesystem::path& high_assembly_csv,
                             const std::string& start_stage, double shear_strain, long long output_interval) {
  std::ostringstream o;
  o << "[scene]\nname = \"bench_" << c.series << "\"\nseed = " << c.seed << "\ndensity = " << num(c.density)
    << "\nsteps = 100000000\noutput_interval = " << output_interval << "\n\n[cell]\nperiodic = true\n\n"
    << "[assembly]\nseries = \"" << c.series << "\"\nfrom = \"" << high_assembly_csv.string() << "\"\n"
    << "overlap_rule = \"expand\"\nfidelity = " << num(c.fidelity) << "\nmin_radius = " << num(c.min_radius)
    << "\nmax_circles = " << c.max_circles << "\n";
  // Written only when not the default, so a greedy case's scene text is what it was.
  if (c.series != "disc" && c.decomposition != "greedy") o << "decomposition = \"" << c.decomposition << "\"\n";
  o << "\n"
    << bench_engines_toml(c, start_stage, shear_strain);
  return o.str();
}

std::filesystem::path prepared_state(const BenchCase& c, const std::filesystem::path& cache_dir,
                                     const std::function<void(const std::string&)>& log,
                                     const std::function<void(const Assembly&)>& on_assembly) {
  namespace fs = std::filesystem;
  const fs::path dir = cache_dir / c.key();
  const fs::path state = dir / "consolidated.state";
  if (fs::exists(state)) return state;
  fs::create_directories(dir);

  // The base assembly: the paper's loose 1000-grain high-angular assembly (Fig. 5 grading); every
  // series and fidelity takes its centroids, orientations and sizes (`from`, paper section 4).
  const fs::path high = bench_high_assembly(c, cache_dir);
  if (!fs::exists(high)) {
    std::ostringstream t;
    t << "[scene]\nname = \"bench_assembly\"\nseed = " << c.seed << "\ndensity = " << num(c.density)
      << "\nsteps = 1\n\n[cell]\nperiodic = true\n\n[assembly]\nseries = \"high\"\ncount = " << c.grains
      << "\ngsd = [[10.0, 0.0], [20.0, 40.0], [30.0, 75.0], [40.0, 100.0]]\nsolid_fraction = 0.40\nseed = " << c.seed
      << "\nboundary = \"periodic\"\n\n"
      << bench_engines_toml(BenchCase{}, "compact", 0.2);
    log("bench: generating the base high assembly (" + std::to_string(c.grains) + " grains) -> " + high.string());
    LoadedScene a = read_scene_text(t.str(), "<bench assembly>", data_dir());
    write_assembly_csv(*a.assembly, high);
  }

  LoadedScene loaded = read_scene_text(bench_scene_toml(c, high, "compact", 1e-6, 1000), "<bench prep " + c.key() + ">",
                                       data_dir());
  Scene& s = loaded.scene;
  if (on_assembly && loaded.assembly) on_assembly(*loaded.assembly);
  setup_engines(s);
  log("bench: preparing " + c.key() + ": " + std::to_string(s.grains.size()) + " grains, " +
      std::to_string(s.elements.size()) + " elements, dt " + num(s.dt) + " s (cached in " + dir.string() + ")");
  const double cpu0 = process_cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<long long> scratch;
  long long next_log = 0;
  while (current_stage(s).index < 3 && !s.stop_requested && s.step < 20000000) {
    advance(s, 500);
    if (s.step >= next_log) {
      const Observation ob = observe(s, scratch);
      char buf[256];
      std::snprintf(buf, sizeof buf, "bench:   step %lld  stage %s  p %.4g Pa  solid fraction %.4f  unbalanced %.3g",
                    static_cast<long long>(s.step), std::string(current_stage(s).name).c_str(), ob.p, ob.solid_fraction, ob.unbalanced);
      log(buf);
      next_log = s.step + 20000;
    }
  }
  if (current_stage(s).index < 3) throw std::runtime_error("bench: preparation of " + c.key() + " did not reach the shear stage");
  save_state_file(s, state);
  const Observation ob = observe(s, scratch);
  nlohmann::ordered_json j;
  j["case"] = c.key();
  j["steps"] = s.step;
  j["dt_s"] = s.dt;
  j["grains"] = s.grains.size();
  j["elements"] = s.elements.size();
  j["p_Pa"] = ob.p;
  j["solid_fraction"] = ob.solid_fraction;
  j["coordination"] = ob.coordination;
  j["cpu_s"] = process_cpu_seconds() - cpu0;
  j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& e : s.engines)
    if (const auto* protocol = dynamic_cast<const Protocol*>(e.get()); protocol && std::string(e->type()) == "biaxial_protocol")
      j["protocol"] = nlohmann::ordered_json::parse(protocol->summary_json());
  write_file_atomic(dir / "prepared.json", j.dump(2) + "\n");
  log("bench: prepared in " + std::to_string(s.step) + " steps (" + num(j["cpu_s"].get<double>()) +
      " s CPU): p " + num(ob.p) + " Pa, solid fraction " + num(ob.solid_fraction) + ", coordination " +
      num(ob.coordination));
  return state;
}

void tile_periodic(Scene& s, int n) {
  if (n <= 1) return;
  s.ensure_pair_keys();  // the history rows exist, in step with the lists
  const std::size_t stride = s.history_layout.stride();
  if (!s.cell.periodic) throw std::invalid_argument("tile_periodic needs a periodic cell");
  const std::size_t G = s.grains.size(), E = s.elements.size();
  const int copies = n * n;
  const Vec2 a1{s.cell.h.xx, s.cell.h.yx}, a2{s.cell.h.xy, s.cell.h.yy};
  GrainArrays g;
  ElementArrays el;
  auto rep = [&](auto& dst, const auto& src) {
    dst.clear();
    dst.reserve(src.size() * static_cast<std::size_t>(copies));
    for (int k = 0; k < copies; ++k) dst.insert(dst.end(), src.begin(), src.end());
  };
  const GrainArrays& o = s.grains;
  // Every per-grain field (core/grain_fields.hpp) is copied; the positions and the element layout
  // are shifted per copy below.
  for (const GrainField& f : grain_fields()) {
    const bool shifted = is_element_layout(f) || f.member == GrainMember{&GrainArrays::x} ||
                         f.member == GrainMember{&GrainArrays::y};
    if (!shifted) std::visit([&](auto m) { rep(g.*m, o.*m); }, f.member);
  }
  rep(el.ox, s.elements.ox), rep(el.oy, s.elements.oy), rep(el.radius, s.elements.radius);
  g.x.reserve(G * copies), g.y.reserve(G * copies), g.first_element.reserve(G * copies), el.grain.reserve(E * copies);
  // Copy k = i + n j sits at i a1 + j a2.
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int k = i + n * j;
      const Vec2 d{i * a1.x + j * a2.x, i * a1.y + j * a2.y};
      for (std::size_t q = 0; q < G; ++q) {
        g.x.push_back(o.x[q] + d.x);
        g.y.push_back(o.y[q] + d.y);
        g.first_element.push_back(o.first_element[q] + k * static_cast<int>(E));
      }
      for (std::size_t e = 0; e < E; ++e) el.grain.push_back(s.elements.grain[e] + k * static_cast<int>(G));
    }
  el.wx.assign(el.grain.size(), 0.0);
  el.wy.assign(el.grain.size(), 0.0);

  // Pairs: b's image (ix, iy) in the small cell lies in copy (i + ix, j + iy); in the big cell that
  // is copy ((i + ix) mod n, (j + iy) mod n) and big image floor((i + ix) / n), likewise for y.
  auto floor_div = [](int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); };
  std::vector<ElementPair> pairs;
  std::vector<double> history;
  pairs.reserve(s.pairs.size() * static_cast<std::size_t>(copies));
  history.reserve(s.pair_history.size() * static_cast<std::size_t>(copies));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      for (std::size_t pi = 0; pi < s.pairs.size(); ++pi) {
        const ElementPair& p = s.pairs[pi];
        const int ti = i + p.image_x, tj = j + p.image_y;
        const int bi = ti - n * floor_div(ti, n), bj = tj - n * floor_div(tj, n);
        ElementPair q = p;
        q.a = p.a + (i + n * j) * static_cast<int>(E);
        q.b = p.b + (bi + n * bj) * static_cast<int>(E);
        q.image_x = static_cast<std::int16_t>(floor_div(ti, n));
        q.image_y = static_cast<std::int16_t>(floor_div(tj, n));
        const std::size_t row = history.size();
        history.insert(history.end(), s.pair_history.begin() + static_cast<std::ptrdiff_t>(pi * stride),
                       s.pair_history.begin() + static_cast<std::ptrdiff_t>((pi + 1) * stride));
        if (q.a > q.b) flip_pair(q, history.data() + row, s.history_layout);  // keeps a < b (scene.hpp)
        pairs.push_back(q);
      }
  s.grains = std::move(g);
  s.elements = std::move(el);
  s.pairs = std::move(pairs);
  s.pair_history = std::move(history);
  sort_pairs(s);
  s.cell.h = {s.cell.h.xx * n, s.cell.h.xy * n, s.cell.h.yx * n, s.cell.h.yy * n};
  s.cell.h_initial = s.cell.h;
  s.initial_domain = {};
  s.pairs_valid = false;
  s.update_all_element_positions();
}

std::string shear_scene_toml(const BenchCase& c, double shear_strain, long long output_interval) {
  // One placeholder grain: the state file replaces grains, elements, cell and contacts.
  std::ostringstream t;
  t << "[scene]\nname = \"bench_shear_" << c.series << "\"\nseed = " << c.seed << "\ndensity = " << num(c.density)
    << "\nsteps = 100000000\noutput_interval = " << output_interval << "\nsnapshots = false\n\n[cell]\nperiodic = true\n"
    << "size = [1.0, 1.0]\n\n[[grain]]\nelements = [[0.5, 0.5, 0.01]]\n\n"
    << bench_engines_toml(c, "shear", shear_strain);
  return t.str();
}

LoadedScene shear_scene(const BenchCase& c, const std::filesystem::path& state_file, int tiles, bool spatial_order) {
  LoadedScene loaded = read_scene_text(shear_scene_toml(c, 2.0, 1000), "<bench shear " + c.key() + ">", data_dir());
  load_state_file(loaded.scene, state_file, false);
  tile_periodic(loaded.scene, tiles);
  if (spatial_order) order_grains_spatially(loaded.scene);
  setup_engines(loaded.scene);
  return loaded;
}

}  // namespace clump2d
