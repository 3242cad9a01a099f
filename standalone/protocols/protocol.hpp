// The role of a protocol beside Engine (core/engine.hpp): a controller that runs a test (the
// biaxial test's stages, the simple shear) and says what the outputs need to know of it: its
// current stage, how far that stage is, where the strain counts from, what it measures itself, and
// its results and validity. The runner, the outputs and Python find the protocols by one
// dynamic_cast over the listed engines (protocols_of) when they set up, never per step.
#pragma once

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "core/math2.hpp"

namespace clump2d {

struct Scene;
struct Observation;

class Protocol {
 public:
  virtual ~Protocol() = default;

  // Why the run's result cannot be trusted, one sentence each (a stage that ended on a step cap
  // or in a degenerate state instead of on its criterion, a protocol that never finished): the
  // runner marks summary.json "valid": false with these and exits 4. Empty when sound.
  virtual std::vector<std::string> invalid_reasons() const { return {}; }

  // After a step in which one of the protocol's stages ended: the tag of that stage's end snapshot
  // ("1_equilibrate"); empty otherwise. The runner writes the snapshot after that step, the state
  // the next stage starts from.
  virtual std::string stage_end_tag() const { return {}; }

  // Extra "key": value pairs for summary.json (the protocol's results), as JSON text fragments.
  virtual std::string summary_json() const { return {}; }

  // A protocol that defines its own specimen (biaxial_protocol's circular specimen: an open disc
  // with no cell or walls) overwrites, after observe() has filled the defaults from the cell or
  // the wall box, the fields it measures: width, height (the driven boundary's size, for the strain
  // columns), area, sxx, syy, sxy, sxx_wall, syy_wall, solid_fraction. Returns true if it did;
  // observe() then derives eps_*, p, q and sin_phi from them. Called per output row, not per step.
  virtual bool refine_observation(const Scene&, Observation&) const { return false; }

  // How far the current stage is toward the criterion that ends it, for the progress display (the
  // ETA of a stage counts from its target, not from the step cap). `fraction` in [0, 1], NaN when
  // the stage has no measurable target; `measure` says what it reads, e.g. "eps_a 0.052 of 0.2".
  // `last_end` is the reason the previous stage ended ("" before any).
  struct StageProgress {
    bool staged = false;  // this protocol runs stages, whether or not it has a reading yet
    double fraction = std::numeric_limits<double>::quiet_NaN();
    std::string measure;
    std::string last_end;
  };
  virtual StageProgress stage_progress() const { return {}; }

  // A protocol whose test is the biaxial one: the runner then computes the shear results of the
  // result schema (run/result_schema.hpp: peak, dilation at 18 %, residual, from the rows of its
  // stage "shear") into summary.json. No other protocol asks for them.
  virtual bool has_shear_results() const { return false; }

  // The current stage (name and index from 0), for the series' stage column, the stage-end
  // snapshot tags and the progress display; false before the first stage. current_stage(scene)
  // answers {"run", 0} when no protocol does.
  struct Stage {
    std::string_view name;
    int index = 0;
  };
  virtual bool current_stage(Stage&) const { return false; }

  // Where the strain columns count from (the biaxial test: the domain at the start of shear; a
  // circular specimen: the driven ellipse at setup): that domain's width and height, m.
  // strain_reference(scene) falls back on Scene::initial_domain.
  virtual bool strain_reference(Vec2& /*size*/) const { return false; }
};

// The listed engines that are protocols, in the listed order (one dynamic_cast per engine).
std::vector<const Protocol*> protocols_of(const Scene&);

// The stage of the first protocol that runs one, else {"run", 0}.
Protocol::Stage current_stage(const std::vector<const Protocol*>& protocols);
Protocol::Stage current_stage(const Scene&);  // one dynamic_cast per engine: per output row, not per step
// Where the strain columns count from (m): the first protocol's strain_reference, else the domain
// at the start of the run (Scene::initial_domain; zero when the scene has no domain).
Vec2 strain_reference(const Scene&);

}  // namespace clump2d
