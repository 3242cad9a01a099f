// Google Benchmark kernels on the dense state of a biaxial shear stage (the state `clump2d bench speed`
// prepares and caches: 1000 high-angular grains consolidated at 1 MPa, paper damping). Each kernel is
// one engine's step, or one piece of the step, on that state; figures are printed, never asserted.
//
//   build/bin/bench_kernels [--benchmark_min_time=0.5s] [--benchmark_filter=Contact]
//   environment: CLUMP2D_BENCH_CACHE (default bench_cache), CLUMP2D_BENCH_GRAINS (default 1000),
//                CLUMP2D_BENCH_SERIES (default high), CLUMP2D_BENCH_TILES (default 1),
//                CLUMP2D_BENCH_ORDER (spatial, the default of `bench speed`, or as_built)
//
// The state is prepared on first use (minutes for 1000 grains) and reused from the cache after.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bench/prepared_state.hpp"
#include "core/engine.hpp"
#include "core/parallel.hpp"
#include "run/runner.hpp"


using namespace clump2d;

namespace {

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

// One prepared scene for every kernel (built on first use), advanced a few steps so that the
// collider, the laws and the integrator have run on it once.
Scene& state() {
  static std::unique_ptr<LoadedScene> loaded;
  if (!loaded) {
    BenchCase c;
    c.series = env_or("CLUMP2D_BENCH_SERIES", "high");
    c.grains = std::atoi(env_or("CLUMP2D_BENCH_GRAINS", "1000").c_str());
    const auto file = prepared_state(c, env_or("CLUMP2D_BENCH_CACHE", "bench_cache"),
                                     [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); });
    loaded = std::make_unique<LoadedScene>(shear_scene(c, file, std::atoi(env_or("CLUMP2D_BENCH_TILES", "1").c_str()),
                                                       env_or("CLUMP2D_BENCH_ORDER", "spatial") == "spatial"));
    advance(loaded->scene, 20);
  }
  return loaded->scene;
}

Engine* engine(Scene& s, const char* type) {
  for (auto& e : s.engines)
    if (std::string(e->type()) == type) return e.get();
  return nullptr;
}

void counters(benchmark::State& st, const Scene& s) {
  std::size_t touching = 0;
  for (const ElementPair& p : s.pairs) touching += p.touching ? 1 : 0;
  st.counters["elements"] = static_cast<double>(s.elements.size());
  st.counters["contacts"] = static_cast<double>(touching);
  st.counters["pairs"] = static_cast<double>(s.pairs.size());
  // Time per element per iteration (kIsIterationInvariantRate | kInvert: seconds per element).
  st.counters["per_element"] = benchmark::Counter(static_cast<double>(s.elements.size()),
                                                  benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// The whole step (every engine of the shear pipeline, as clump2d run does it).
void BM_FullStep(benchmark::State& st) {
  Scene& s = state();
  for (auto _ : st) advance(s, 1);
  counters(st, s);
}

// One pass of the contact law over every candidate pair (forces, torques, virial, energy).
void BM_ContactLaw(benchmark::State& st) {
  Scene& s = state();
  Engine* law = engine(s, "linear_spring");
  for (auto _ : st) {
    s.reset_forces();
    law->step(s);
    benchmark::ClobberMemory();
  }
  counters(st, s);
}

// The contact dashpots' pass over the touching pairs (after the law marked them).
void BM_ContactDashpot(benchmark::State& st) {
  Scene& s = state();
  Engine* dashpot = engine(s, "contact_dashpot");
  for (auto _ : st) {
    dashpot->step(s);
    benchmark::ClobberMemory();
  }
  counters(st, s);
}

// A full collider rebuild (cell lists, candidate pairs, history carried over).
void BM_ColliderRebuild(benchmark::State& st) {
  Scene& s = state();
  Engine* col = engine(s, "verlet_collider");
  for (auto _ : st) {
    s.pairs_valid = false;
    col->step(s);
    benchmark::ClobberMemory();
  }
  counters(st, s);
}

// The collider's per-step work when no rebuild is due (the displacement check).
void BM_ColliderCheck(benchmark::State& st) {
  Scene& s = state();
  Engine* col = engine(s, "verlet_collider");
  for (auto _ : st) {
    col->step(s);
    benchmark::ClobberMemory();
  }
  counters(st, s);
}

// The integrator (velocities, positions, element world positions) on this step's forces.
void BM_Leapfrog(benchmark::State& st) {
  Scene& s = state();
  Engine* lf = engine(s, "leapfrog");
  for (auto _ : st) {
    lf->step(s);
    benchmark::ClobberMemory();
  }
  counters(st, s);
}

// Element world positions from the grains alone (part of the integrator's work).
void BM_ElementPositions(benchmark::State& st) {
  Scene& s = state();
  for (auto _ : st) {
    s.update_all_element_positions();
    benchmark::ClobberMemory();
  }
  counters(st, s);
}

// The machine's memory bandwidth, for reading the large-N figures: a STREAM-style triad
// a = b + s c over three 32 MiB arrays (far beyond any cache), bytes_per_second = 3 x 8 B per index
// (the write-allocate read of a not counted, as STREAM does not).
void BM_StreamTriad(benchmark::State& st) {
  const std::size_t n = std::size_t{4} << 20;  // 4 Mi doubles = 32 MiB per array
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  for (auto _ : st) {
    double* const pa = a.data();
    const double* const pb = b.data();
    const double* const pc = c.data();
    for (std::size_t i = 0; i < n; ++i) pa[i] = pb[i] + 3.0 * pc[i];
    benchmark::ClobberMemory();
  }
  st.SetBytesProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(3 * n * sizeof(double)));
}

BENCHMARK(BM_FullStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContactLaw)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContactDashpot)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ColliderRebuild)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ColliderCheck)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Leapfrog)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ElementPositions)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StreamTriad)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  // The step's threads: CLUMP2D_THREADS (core/parallel.hpp), default 1.
  std::printf("bench_kernels: %d step thread(s)\n", step_threads());
  benchmark::AddCustomContext("threads", std::to_string(step_threads()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
