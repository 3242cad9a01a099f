// clump2d bench speed: time of the native step on the dense, quasi-static state a biaxial test's
// shear stage runs on. Each series' assembly is prepared through biaxial_protocol to the end of
// consolidation at sigma0 (cached under --cache), then K steps of the shear stage are timed; the
// larger sizes tile the prepared periodic cell n x n (same contact statistics, no new preparation).
// Figures are printed and written (--out), never asserted: timings belong to benchmarks, not tests.
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/prepared_state.hpp"
#include "bench_command.hpp"
#include "cli/cli_errors.hpp"
#include "core/output_target.hpp"
#include "clump2d_build_info.hpp"  // generated: CLUMP2D_GIT_COMMIT
#include "core/parallel.hpp"
#include "core/state_io.hpp"
#include "run/runner.hpp"


namespace clump2d {

double bench_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double bench_peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

std::string bench_provenance() {
  // The commit the build was configured from: an installed binary has no source tree to ask git.
  const std::string commit = CLUMP2D_GIT_COMMIT;
  char date[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M", std::localtime(&now));
  char host[64] = {0};
  ::gethostname(host, sizeof host - 1);
  return "commit " + commit + ", " + date + ", " + host + ", " + std::to_string(::sysconf(_SC_NPROCESSORS_ONLN)) + " cpus";
}

// The step's threads are the engine's setting (core/parallel.hpp), not OpenMP's global count.
int bench_set_threads(int n) {
  if (n > 0) set_step_threads(n);
  return step_threads();
}

namespace {

struct SpeedArgs {
  std::vector<std::string> series{"high", "medium", "round"};
  int grains = 1000;
  std::vector<int> tiles{1, 2, 4, 8};
  std::vector<int> threads{1};
  // Grain numbering of the timed state: as_built (the preparation's, tiled copy by copy) or spatial
  // (band order after the tiling, core/spatial_order.hpp; what `[scene] grain_order` gives a run).
  std::vector<std::string> orders{"spatial"};
  long long min_parallel = -1;  // loops shorter than this stay serial (core/parallel.hpp); -1 = the default
  long long steps = 2000;   // timed steps at tiles = 1; larger tilings take steps / tiles^2 (at least min_steps)
  long long min_steps = 50;
  long long warmup = 100;
  std::string cache = "bench_cache";
  std::string out;
  std::string damping = "paper";
  // greedy (the default) or corners, the campaign's clumps (cases/paper/assembly_*.toml).
  std::string decomposition = "greedy";
  double fidelity = 0.02;
  double min_radius = -1;  // fraction of d_eq; < 0: the decomposition's campaign value (greedy 0.03, corners 0.015)
  int max_circles = 0;
};

struct SpeedRow {
  std::string series, order;
  int tiles = 1, threads = 1;
  std::size_t grains = 0, elements = 0, contacts = 0, candidates = 0;
  double dt = 0, wall = 0, cpu = 0, rss = 0;
  long long steps = 0, rebuilds = 0;
};

void run_speed(const SpeedArgs& a) {
  const std::string prov = bench_provenance();
  if (a.min_parallel >= 0) set_min_parallel_items(static_cast<std::size_t>(a.min_parallel));
  std::printf("clump2d bench speed: %s\n", prov.c_str());
  std::printf("threaded loops from %zu items (elements or candidate pairs; fewer run on one thread)\n", min_parallel_items());
  const double min_radius = a.min_radius >= 0 ? a.min_radius : (a.decomposition == "corners" ? 0.015 : 0.03);
  std::printf("state: %d grains prepared through biaxial_protocol to the end of consolidation (cache %s), "
              "timed in the shear stage; damping %s; %s decomposition, fidelity %g, min radius %g d_eq\n",
              a.grains, a.cache.c_str(), a.damping.c_str(), a.decomposition.c_str(), a.fidelity, min_radius);
  std::fflush(stdout);
  auto log = [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); };
  std::vector<SpeedRow> rows;
  const char* header = "%-7s %-8s %6s %8s %9s %9s %9s %10s %3s %7s %5s %11s %11s %9s %9s %9s %10s %9s\n";
  bool header_done = false;
  for (const std::string& series : a.series) {
    BenchCase c;
    c.series = series;
    c.grains = a.grains;
    c.damping = a.damping;
    c.fidelity = a.fidelity;
    c.min_radius = min_radius;
    c.max_circles = a.max_circles;
    c.decomposition = a.decomposition;
    const std::filesystem::path state = prepared_state(c, a.cache, log);
    for (int tiles : a.tiles)
      for (const std::string& order : a.orders)
      for (int threads : a.threads) {
        const int in_force = bench_set_threads(threads);
        LoadedScene loaded = shear_scene(c, state, tiles, order == "spatial");
        Scene& s = loaded.scene;
        advance(s, a.warmup);  // first collider build, caches warm
        const long long steps = std::max(a.min_steps, a.steps / (static_cast<long long>(tiles) * tiles));
        // Step one at a time to count collider rebuilds (the collider swaps in a new pair vector
        // when it rebuilds): a rebuild costs tens of steps, so the count explains most of the
        // spread between runs of different lengths.
        long long rebuilds = 0;
        const ElementPair* list = s.pairs.data();
        const double c0 = bench_cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        for (long long i = 0; i < steps; ++i) {
          advance(s, 1);
          if (s.pairs.data() != list) {
            ++rebuilds;
            list = s.pairs.data();
          }
        }
        SpeedRow r;
        r.rebuilds = rebuilds;
        r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        r.cpu = bench_cpu_seconds() - c0;
        r.series = series;
        r.tiles = tiles;
        r.order = order;
        r.threads = in_force;
        r.grains = s.grains.size();
        r.elements = s.elements.size();
        r.candidates = s.pairs.size();
        for (const ElementPair& p : s.pairs) r.contacts += p.touching ? 1 : 0;
        r.dt = s.dt;
        r.steps = steps;
        r.rss = bench_peak_rss_mib();
        rows.push_back(r);
        if (!header_done) {
          std::printf(header, "series", "order", "tiles", "grains", "elements", "contacts", "cand.", "dt_s", "thr", "steps",
                      "rebld", "ns/step_cpu", "ns/step_wal", "ns/el_cpu", "ns/el_wal", "ns/ct_cpu", "steps/s", "peak_MiB");
          header_done = true;
        }
        const double ns_cpu = 1e9 * r.cpu / static_cast<double>(steps), ns_wall = 1e9 * r.wall / static_cast<double>(steps);
        std::printf("%-7s %-8s %6d %8zu %9zu %9zu %9zu %10.4g %3d %7lld %5lld %11.0f %11.0f %9.2f %9.2f %9.2f %10.1f %9.1f\n",
                    series.c_str(), order.c_str(), tiles, r.grains, r.elements, r.contacts, r.candidates, r.dt, r.threads, steps, r.rebuilds, ns_cpu,
                    ns_wall, ns_cpu / static_cast<double>(r.elements), ns_wall / static_cast<double>(r.elements), r.contacts ? ns_cpu / static_cast<double>(r.contacts) : 0.0,
                    static_cast<double>(steps) / r.wall, r.rss);
        std::fflush(stdout);
      }
  }
  if (a.out.empty()) return;
  std::ostringstream csv;
  csv << "series,order,tiles,grains,elements,contacts,candidate_pairs,dt_s,threads,steps,collider_rebuilds,wall_s,cpu_s,ns_per_step_wall,"
         "ns_per_step_cpu,ns_per_element_step_wall,ns_per_element_step_cpu,ns_per_contact_step_wall,"
         "ns_per_contact_step_cpu,steps_per_s_wall,peak_rss_MiB,ns_per_grain_step_cpu,candidates_per_contact\n";
  nlohmann::ordered_json j;
  j["provenance"] = prov;
  j["prepared_grains"] = a.grains;
  j["damping"] = a.damping;
  j["decomposition"] = a.decomposition;
  j["fidelity"] = a.fidelity;
  j["min_radius"] = min_radius;
  j["rows"] = nlohmann::ordered_json::array();
  for (const SpeedRow& r : rows) {
    const double nw = 1e9 * r.wall / static_cast<double>(r.steps), nc = 1e9 * r.cpu / static_cast<double>(r.steps);
    const double ct = r.contacts ? static_cast<double>(r.contacts) : 1.0;
    const double per_grain = nc / static_cast<double>(r.grains), cand_per_contact = static_cast<double>(r.candidates) / ct;
    char line[640];
    std::snprintf(line, sizeof line, "%s,%s,%d,%zu,%zu,%zu,%zu,%.6g,%d,%lld,%lld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.1f,%.6g,%.6g\n",
                  r.series.c_str(), r.order.c_str(), r.tiles, r.grains, r.elements, r.contacts, r.candidates, r.dt, r.threads, r.steps,
                  r.rebuilds, r.wall, r.cpu, nw, nc, nw / static_cast<double>(r.elements), nc / static_cast<double>(r.elements), nw / ct, nc / ct,
                  static_cast<double>(r.steps) / r.wall, r.rss, per_grain, cand_per_contact);
    csv << line;
    j["rows"].push_back({{"series", r.series}, {"order", r.order}, {"tiles", r.tiles}, {"grains", r.grains}, {"elements", r.elements},
                         {"contacts", r.contacts}, {"candidate_pairs", r.candidates}, {"dt_s", r.dt},
                         {"threads", r.threads}, {"steps", r.steps}, {"collider_rebuilds", r.rebuilds}, {"wall_s", r.wall}, {"cpu_s", r.cpu},
                         {"ns_per_step_wall", nw}, {"ns_per_step_cpu", nc}, {"ns_per_element_step_wall", nw / static_cast<double>(r.elements)},
                         {"ns_per_element_step_cpu", nc / static_cast<double>(r.elements)}, {"ns_per_contact_step_cpu", nc / ct},
                         {"steps_per_s_wall", static_cast<double>(r.steps) / r.wall}, {"peak_rss_MiB", r.rss},
                         {"ns_per_grain_step_cpu", per_grain}, {"candidates_per_contact", cand_per_contact}});
  }
  std::filesystem::path out = a.out;
  if (out.extension() == ".json") out.replace_extension(".csv");
  write_file_atomic(out, csv.str());
  std::filesystem::path js = out;
  js.replace_extension(".json");
  write_file_atomic(js, j.dump(2) + "\n");
  std::printf("wrote %s and %s\n", out.string().c_str(), js.string().c_str());
}

}  // namespace

void register_bench_command(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "benchmarks: speed (time per step on dense biaxial states), accuracy (fidelity and timestep ladders)");
  bench->require_subcommand(1);
  auto a = std::make_shared<SpeedArgs>();
  CLI::App* sp = bench->add_subcommand("speed", "ns per element-step and per contact-step, steps/s, peak memory on the dense state of a biaxial shear stage");
  sp->add_option("--series", a->series, "shape series (high, medium, round, disc)")->delimiter(',');
  sp->add_option("--grains", a->grains, "grains of the prepared assembly (paper: 1000)");
  sp->add_option("--tiles", a->tiles, "tilings n of the prepared cell (n x n copies: 1,2,4,8 = 1k, 4k, 16k, 64k grains)")->delimiter(',');
  sp->add_option("--threads", a->threads, "thread counts of the step to time (results are identical for any count)")->delimiter(',');
  sp->add_option("--order", a->orders, "grain numbering of the timed state: spatial (Morton order after the tiling) and/or as_built")
      ->delimiter(',')
      ->check(CLI::IsMember({"spatial", "as_built"}));
  sp->add_option("--min-parallel", a->min_parallel,
                 "loops over fewer items (elements, candidate pairs) run on one thread (default 65536, core/parallel.hpp)")
      ->check(CLI::NonNegativeNumber);
  sp->add_option("--steps", a->steps, "timed steps at tiles = 1 (steps / tiles^2 for larger tilings)");
  sp->add_option("--min-steps", a->min_steps, "fewest timed steps of any tiling");
  sp->add_option("--warmup", a->warmup, "untimed steps before timing (first collider build)");
  sp->add_option("--cache", a->cache, "directory of prepared states (reused by later benches)");
  sp->add_option("--out", a->out, "write the table as CSV (and JSON beside it)");
  sp->add_option("--damping", a->damping, "paper (global 5 1/s + dashpots 0.01, cases/paper) or local (local_damping 0.3)");
  sp->add_option("--fidelity", a->fidelity, "[assembly] fidelity of the decomposition");
  sp->add_option("--decomposition", a->decomposition,
                 "[assembly] decomposition: greedy (area cover) or corners (the campaign's corner-keeping clumps)")
      ->check(CLI::IsMember({"greedy", "corners"}));
  sp->add_option("--min-radius", a->min_radius, "[assembly] min_radius (default: greedy 0.03, corners 0.015, the campaign's)");
  sp->add_option("--max-circles", a->max_circles, "[assembly] max_circles (0 = none)");
  sp->callback([a] {
    guarded([&] {
      if (!a->out.empty()) {
        // The CSV and the JSON beside it, refused up front when either is not a regular file.
        std::filesystem::path out = a->out;
        if (out.extension() == ".json") out.replace_extension(".csv");
        check_output_target(out, "", "--out");
        check_output_target(std::filesystem::path(out).replace_extension(".json"), "", "--out");
      }
      run_speed(*a);
    });
  });
  register_bench_accuracy(*bench);
}

}  // namespace clump2d
