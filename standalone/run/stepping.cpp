#include <cmath>
#include <stdexcept>
#include <string>

#include "core/cell_collapse_error.hpp"
#include "core/engine.hpp"
#include "core/input_error.hpp"
#include "protocols/observables.hpp"
#include "run/run_guards.hpp"
#include "run/runner.hpp"

// The step and the engines' setup, shared by run_scene, the Python module and the bench
// (runner.hpp).
namespace clump2d {

void setup_engines(Scene& scene, bool start_ledger) {
  try {
    scene.ensure_history_layout();  // every engine's history offset before any setup builds pairs
  } catch (const std::invalid_argument& ex) {
    throw InputError(scene.scene_file, "engine", ex.what());
  }
  for (auto& e : scene.engines) {
    try {
      e->setup(scene);
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& ex) {
      // Errors found at setup are input errors too (exit 2), named by the engine.
      throw InputError(scene.scene_file, std::string("engine.") + e->type(), ex.what());
    }
  }
  if (!(scene.dt > 0.0) || !std::isfinite(scene.dt))
    throw InputError(scene.scene_file, "scene.dt", "timestep is not positive after setup (give dt or list critical_timestep)");
  if (start_ledger) scene.energy.initial = scene.kinetic_energy() + scene.elastic_energy;
  double w, h;
  if (scene.initial_domain.x <= 0.0 && domain_size(scene, w, h)) scene.initial_domain = {w, h};
}

void step_once(Scene& scene) {
  scene.reset_forces();
  for (auto& e : scene.engines) e->step(scene);
  ++scene.step;
  scene.time += scene.dt;
}

void advance(Scene& scene, long long steps) {
  for (long long i = 0; i < steps && !scene.stop_requested; ++i) step_once(scene);
}

std::string advance_checked(Scene& scene, long long steps) {
  const StepGuard guard(scene);
  for (long long i = 0; i < steps && !scene.stop_requested; ++i) {
    try {
      step_once(scene);
    } catch (const CellCollapseError& e) {
      return "numerical failure at step " + std::to_string(scene.step + 1) + ": " + e.what() +
             " (the cell was compressed below the collider's limit: a crushed packing)";
    }
    if (std::string why = guard.check(scene); !why.empty())
      return "numerical blow-up at step " + std::to_string(scene.step) + ": " + why;
  }
  return "";
}

}  // namespace clump2d
