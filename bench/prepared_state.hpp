// Dense, quasi-static biaxial states for benchmarks: an assembly of one shape series prepared through
// biaxial_protocol up to the end of consolidation at sigma0 (the state the shear stage starts from),
// cached on disk keyed by every parameter that shapes it, and tiled n x n in its periodic cell to
// make larger states with the same contact statistics without a new preparation.
//
// Used by `clump2d bench speed|accuracy` (standalone/cli/bench_*_command.cpp) and the Google
// Benchmark kernels (bench/bench_kernels.cpp), so all of them time the same kind of state.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "run/scene_reader.hpp"

namespace clump2d {

// Everything that shapes the prepared state and the stepping timed on it. Defaults: the seed
// paper's Table 1 (kn = ks = 2.45e9 N/m, mu = 0.5, rho = 2000 kg/m^3) and its 1000-grain assembly
// (Fig. 5 grading, loose at solid fraction 0.40, seed 1, fidelity 0.02 of d_eq, min radius 0.03),
// damping as the paper cases read "5 & 0.01" (cases/paper/README.md).
struct BenchCase {
  std::string series = "high";  // high, medium, round, disc (medium/round/disc reuse the high centroids)
  int grains = 1000;
  int seed = 1;
  double fidelity = 0.02;   // fraction of d_eq ([assembly] fidelity)
  double min_radius = 0.03; // fraction of d_eq
  int max_circles = 0;      // circle budget per grain (0 = as fidelity needs)
  // "greedy" (area cover) or "corners" (the campaign's corner-keeping clumps, cases/paper:
  // fidelity 0.02, min_radius 0.015); [assembly] decomposition.
  std::string decomposition = "greedy";
  double sigma0 = 1e6;      // Pa, consolidation / lateral stress
  double kn = 2.45e9, ks = 2.45e9;  // N/m per unit thickness (Table 1)
  double mu = 0.5;
  double density = 2000.0;  // kg/m^3
  std::string damping = "paper";  // paper: global_damping alpha 5 1/s + contact_dashpot 0.01; local: local_damping 0.3
  double compact_rate = 10.0;     // 1/s, stage 1 (dynamic; the consolidation servo does the rest)
  double compact_p = 2e5;         // Pa, stage 1 stops here (sigma0 / 5)
  double shear_rate = 0.5;        // 1/s (paper 0.0005 x 1000)
  double safety = 0.5;            // dt = safety x critical
  std::string key() const;        // cache key: every field, human-readable
};

// The [[engine]] list of the case (collider, law, damping, protocol, integrator, timestep) with the
// protocol starting at `start_stage` and stopping at `shear_strain` of axial strain.
std::string bench_engines_toml(const BenchCase& c, const std::string& start_stage, double shear_strain);

// Scene text with the case's assembly (generated, or `from` the high assembly file for the other
// series) and engines; output_interval for runs through run_scene.
std::string bench_scene_toml(const BenchCase& c, const std::filesystem::path& high_assembly_csv,
                             const std::string& start_stage, double shear_strain, long long output_interval);

// Path of the case's consolidated state in `cache_dir`, preparing it first when absent (compact,
// equilibrate, consolidate at sigma0; minutes for 1000 grains). `log` receives progress lines.
// `on_assembly`, when given, sees the built assembly (types with outlines and circles) before the
// preparation runs; it is not called when the state comes from the cache.
struct Assembly;
std::filesystem::path prepared_state(const BenchCase& c, const std::filesystem::path& cache_dir,
                                     const std::function<void(const std::string&)>& log,
                                     const std::function<void(const Assembly&)>& on_assembly = {});

// Path of the base high assembly CSV for c.grains and c.seed in cache_dir (written by prepared_state).
std::filesystem::path bench_high_assembly(const BenchCase& c, const std::filesystem::path& cache_dir);

// A scene ready to step the shear stage from the prepared state: the case's engines with
// start_stage = shear, the mechanical state loaded, tiled `tiles` x `tiles` (1 = as prepared), and
// the engines set up. The protocol shears without stopping (shear_strain = 2). spatial_order: the
// grains are renumbered in Morton order after the tiling (order_grains_spatially, core/spatial_order.hpp).
LoadedScene shear_scene(const BenchCase& c, const std::filesystem::path& state_file, int tiles, bool spatial_order = false);

// The text shear_scene reads: one placeholder grain (a state file replaces it: `clump2d run --from`
// or load_state_file) and the case's engines starting at the shear stage.
std::string shear_scene_toml(const BenchCase& c, double shear_strain, long long output_interval);

// Replicates the periodic cell's grains, elements and element pairs (with their tangential history)
// n x n times: an exact state of the n^2 larger cell (every contact of the original is present in
// every copy, across copy boundaries through the neighbouring copy). Pairs are kept with a < b: a
// pair turned round keeps a scalar shear history (linear_spring, read from the scene's engines) and
// negates a vector one (yade_cundall_strack, liggghts_hooke_stiffness).
void tile_periodic(Scene& s, int n);

}  // namespace clump2d
