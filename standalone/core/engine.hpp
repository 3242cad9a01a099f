// An engine is one effect the scene lists (contact law, damping, integrator, controller, ...).
// The scene's ordered engine list is the simulation, as in YADE's O.engines and LAMMPS' fixes: only
// listed engines run, in the listed order. One virtual call per engine per step; inside, an engine
// runs plain loops over the Scene's arrays (no virtual call per contact).
#pragma once

#include <iosfwd>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "core/params.hpp"
#include "core/scene.hpp"

namespace clump2d {

struct Scene;
struct Observation;
class StateWriter;
class StateReader;
class ContactDashpot;


class Engine {
 public:
  explicit Engine(ParamValues params) : params_(std::move(params)) {}
  virtual ~Engine() = default;

  virtual const char* type() const = 0;

  // Called once, after the scene is built and before the first step (and again after a restart).
  virtual void setup(Scene&) {}
  // Called every step, in the listed order.
  virtual void step(Scene&) = 0;

  // Internal state that must survive a checkpoint (servo integrators, stage counters, ...).
  // load_state is called before setup (on --resume, and on --from for an engine that
  // continues_from_state), so that setup can keep what was restored instead of recomputing it.
  virtual void save_state(StateWriter&) const {}
  virtual void load_state(StateReader&) {}

  // True for an engine whose state is derived from the mechanics it runs on (the collider's Verlet
  // references, the timestep's estimate) and may therefore be carried into another scene that
  // starts --from a saved state, when the engine's type and parameters are the same: the run then
  // continues bit for bit. Controllers (a protocol starting a new test) answer false.
  virtual bool continues_from_state() const { return false; }

  // Why the run's result cannot be trusted, one sentence each (a stage that ended on a step cap
  // or in a degenerate state instead of on its criterion, a protocol that never finished): the
  // runner marks summary.json "valid": false with these and exits 4. Empty when sound.
  virtual std::vector<std::string> invalid_reasons() const { return {}; }

  // After a step in which one of the engine's stages ended: the tag of that stage's end snapshot
  // ("1_equilibrate"); empty otherwise. The runner writes the snapshot after that step, the state
  // the next stage starts from.
  virtual std::string stage_end_tag() const { return {}; }

  // Extra "key": value pairs for summary.json (e.g. a protocol's results), as JSON text fragments.
  virtual std::string summary_json() const { return {}; }

  // A controller that defines its own specimen (biaxial_protocol's circular specimen: an open disc
  // with no cell or walls) overwrites, after observe() has filled the defaults from the cell or
  // the wall box, the fields it measures: width, height (the driven boundary's size, for the strain
  // columns), area, sxx, syy, sxy, sxx_wall, syy_wall, solid_fraction. Returns true if it did;
  // observe() then derives eps_*, p, q and sin_phi from them. Called per output row, not per step.
  virtual bool refine_observation(const Scene&, Observation&) const { return false; }

  // The values this engine keeps per contact between steps (its springs), named, with how each
  // turns when a pair is turned round (scene.hpp, HistorySlot); none by default. The scene puts
  // every engine's slots side by side (PairHistoryLayout) and tells each its offset there.
  virtual std::vector<HistorySlot> history_slots() const { return {}; }
  void set_history_offset(std::size_t offset) { history_offset_ = offset; }
  std::size_t history_offset() const { return history_offset_; }

  // A contact law: the tangential force (N/m) at which an element pair (or, `wall`, an
  // element-wall contact) carrying normal force `normal_force` (N/m) slides this step (friction in
  // force, cohesion included); NaN for every other engine. Read by outputs (the contact network's
  // sliding flag), never per step.
  virtual double slip_limit(const Scene&, double /*normal_force*/, bool /*wall*/) const {
    return std::numeric_limits<double>::quiet_NaN();
  }

  // A protocol: how far its current stage is toward the criterion that ends it, for the progress
  // display (the ETA of a stage counts from its target, not from the step cap). `fraction` in
  // [0, 1], NaN when the stage has no measurable target; `measure` says what it reads, e.g.
  // "eps_a 0.052 of 0.2". `last_end` is the reason the previous stage ended ("" before any).
  struct StageProgress {
    bool staged = false;  // this engine runs stages (a protocol), whether or not it has a reading yet
    double fraction = std::numeric_limits<double>::quiet_NaN();
    std::string measure;
    std::string last_end;
  };
  virtual StageProgress stage_progress() const { return {}; }
  // A protocol whose test is the biaxial one: the runner then computes the shear results of the
  // result schema (run/result_schema.hpp: peak, dilation at 18 %, residual, from the rows of its
  // stage "shear") into summary.json. No other engine asks for them.
  virtual bool has_shear_results() const { return false; }

  // A protocol that runs in stages: the current one (name and index from 0), for the series'
  // stage column, the stage-end snapshot tags and the progress display. current_stage(scene)
  // answers {"run", 0} when no engine does.
  struct Stage {
    std::string_view name;
    int index = 0;
  };
  virtual bool current_stage(Stage&) const { return false; }
  // A protocol that sets where the strain columns count from (the biaxial test: the domain at the
  // start of shear; a circular specimen: the driven ellipse at setup): that domain's width and
  // height, m. strain_reference(scene) falls back on Scene::initial_domain.
  virtual bool strain_reference(Vec2& /*size*/) const { return false; }
  // A contact law: use Coulomb coefficient `mu` for element pairs from the next pass on, in place
  // of its own mu (a protocol stage that compacts with low friction sets it each step); element-wall
  // contacts keep the law's wall_mu (plugin/coulomb_friction.hpp says why). mu < 0 gives the law
  // its own mu back. Returns whether this engine has a friction to override.
  virtual bool override_friction(double /*mu*/) { return false; }

  // The contact_dashpot a contact law listed directly before it may fuse into its own pass
  // (plugin/contact_law.hpp); null for every other engine.
  virtual ContactDashpot* as_fusable_dashpot() { return nullptr; }

  const ParamValues& params() const { return params_; }

 protected:
  ParamValues params_;
  std::size_t history_offset_ = 0;
};

// The stage of the first engine that runs stages, else {"run", 0}.
Engine::Stage current_stage(const Scene&);
// Where the strain columns count from (m): the first engine's strain_reference, else the domain at
// the start of the run (Scene::initial_domain; zero when the scene has no domain).
Vec2 strain_reference(const Scene&);
// Sets (mu >= 0) or lifts (mu < 0) every listed contact law's friction override.
void override_friction(Scene&, double mu);

}  // namespace clump2d
