// Speed of the native step on dense clumped assemblies: ns per element-step and per contact-step,
// steps/s and peak memory, for N grains of a shape series. Figures are printed, never asserted
// (timings belong to benchmarks, not tests).
//
//   build/bin/bench_speed [--series high] [--grains 1000,4000] [--steps 2000] [--pressure 1e6]
//   (environment SKIN=0.05 overrides the collider's skin_factor, to study the Verlet trade-off)
//
// Each assembly is generated loose, compacted isotropically in the periodic cell with local damping
// until the mean Love stress reaches --pressure, then timed over --steps steps of the same pipeline
// the biaxial scenes use (collider, linear_spring, local_damping, leapfrog) at the same strain rate.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "protocols/observables.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

using namespace clump2d;

namespace {

std::string scene_text(const std::string& series, int grains, double rate) {
  std::ostringstream o;
  o << "[scene]\nname = \"bench\"\nsteps = 1000000000\nseed = 7\n"
    << "[assembly]\nseries = \"" << series << "\"\ncount = " << grains << "\nsolid_fraction = 0.55\nseed = 7\n"
    << "[cell]\nperiodic = true\n"
    << "[[engine]]\ntype = \"verlet_collider\"\n"
    << (std::getenv("SKIN") ? std::string("skin_factor = ") + std::getenv("SKIN") + "\n" : std::string())
    << "[[engine]]\ntype = \"linear_spring\"\nkn = 2.45e9\nks = 2.45e9\nmu = 0.5\n"
    << "[[engine]]\ntype = \"local_damping\"\nlambda = 0.3\n"
    << "[[engine]]\ntype = \"leapfrog\"\n"
    << "[[engine]]\ntype = \"critical_timestep\"\nsafety = 0.5\ninterval = 500\n";
  (void)rate;
  return o.str();
}

long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace

int main(int argc, char** argv) {
  std::string series = "high", grain_list = "1000,4000";
  long long steps = 2000;
  double pressure = 1e6, rate = 2.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--series") series = v;
    else if (k == "--grains") grain_list = v;
    else if (k == "--steps") steps = std::atoll(v.c_str());
    else if (k == "--pressure") pressure = std::atof(v.c_str());
    else if (k == "--rate") rate = std::atof(v.c_str());
    else {
      std::fprintf(stderr, "bench_speed: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  std::printf("series,grains,elements,contacts,candidate_pairs,dt_s,compaction_steps,timed_steps,ns_per_step,ns_per_element_step,ns_per_contact_step,steps_per_s,collider_rebuilds,peak_rss_MiB\n");
  std::stringstream list(grain_list);
  std::string item;
  while (std::getline(list, item, ',')) {
    const int n = std::atoi(item.c_str());
    LoadedScene loaded = read_scene_text(scene_text(series, n, rate), "<bench>", CLUMP2D_SOURCE_DIR);
    Scene& s = loaded.scene;
    setup_engines(s);
    // Compact: isotropic strain rate until the target mean stress.
    s.cell.velocity_gradient = {-rate, 0.0, 0.0, -rate};
    std::vector<long long> scratch;
    long long compaction = 0;
    while (compaction < 2000000) {
      advance(s, 200);
      compaction += 200;
      if (observe(s, scratch).p >= pressure) break;
    }
    // Keep straining slowly while timing, as in a shear stage.
    s.cell.velocity_gradient = {0.05, 0.0, 0.0, -0.05};
    const auto t0 = std::chrono::steady_clock::now();
    advance(s, steps);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    long long contacts = 0;
    for (const ElementPair& p : s.pairs) contacts += p.touching ? 1 : 0;
    const double ns_step = 1e9 * sec / static_cast<double>(steps);
    std::printf("%s,%d,%zu,%lld,%zu,%.4g,%lld,%lld,%.1f,%.2f,%.2f,%.1f,-,%.1f\n", series.c_str(), n, s.elements.size(),
                contacts, s.pairs.size(), s.dt, compaction, steps, ns_step, ns_step / static_cast<double>(s.elements.size()),
                contacts > 0 ? ns_step / static_cast<double>(contacts) : 0.0, static_cast<double>(steps) / sec, static_cast<double>(peak_rss_kib()) / 1024.0);
    std::fflush(stdout);
  }
  return 0;
}
