// BiaxialProtocol: its parameters (the scene keys, their defaults and checks) and construction.
#include "protocols/biaxial_protocol.hpp"

#include <string>

#include "core/input_error.hpp"
#include "protocols/compact_stage.hpp"
#include "protocols/consolidate_stage.hpp"
#include "protocols/equilibrate_stage.hpp"
#include "protocols/shear_paths.hpp"

namespace clump2d {

namespace {
int stage_of(const std::string& name) {
  for (int i = 0; i < 4; ++i)
    if (name == kBiaxialStageNames[i]) return i;
  return 0;
}
double optional_or(const ParamValues& p, const char* key, double fallback) {
  return p.given(key) ? p.number(key) : fallback;
}
}  // namespace

BiaxialProtocol::BiaxialProtocol(ParamValues p)
    : Engine(std::move(p)),
      circular_(params_.string("boundary") == "circular"),
      start_stage_(stage_of(params_.string("start_stage"))),
      check_interval_(params_.integer("check_interval")),
      stiffness_interval_(params_.integer("stiffness_interval")),
      shear_rate_(params_.number("shear_rate")) {
  seq_.sigma0 = params_.number("sigma0");
  seq_.end_stage = stage_of(params_.string("end_stage"));
  seq_.boundary = make_biaxial_boundary(params_.string("boundary"), params_.boolean("kinetic_stress"),
                                        params_.string("wall_stress") != "wall_force", params_.number("circular_layer"),
                                        params_.number("circular_margin"), params_.number("circular_servo_time"));
  ServoSettings s;
  s.gain = params_.number("servo_gain");
  s.integral_gain = optional_or(params_, "servo_integral_gain", -1.0);
  // The circle's lateral servo answers through the specimen's waves, so at 20 1/s (40 times the
  // axial rate) it falls into a bang-bang cycle with angular grains (docs/shape_study.md, "The circular
  // specimen"); 4 times the axial rate is twice the lateral rate of a quasi-static shear dilating at
  // 20 degrees (-eps_lateral' = eps_a' (1 + sin psi) / (1 - sin psi) = 2.04 eps_a').
  s.max_rate = circular_ && !params_.given("servo_max_rate") ? kCircularRateLimitOverAxialRate * shear_rate_
                                                             : params_.number("servo_max_rate");
  seq_.servos.x = StressServo(s);
  seq_.servos.y = StressServo(s);
  compact_ = std::make_unique<CompactStage>(params_);
  equilibrate_ = std::make_unique<EquilibrateStage>(params_);
  consolidate_ = std::make_unique<ConsolidateStage>(params_);
  shear_ = shear_path(params_).make(params_, s.max_rate);
  stages_[Compact] = compact_.get();
  stages_[Equilibrate] = equilibrate_.get();
  stages_[Consolidate] = consolidate_.get();
  stages_[Shear] = shear_.get();
}

void BiaxialProtocol::check_keys(const Scene& scene) const {
  // A path's own keys mean nothing on another path: refuse them rather than run a test they do not
  // describe.
  const std::string path = shear_path(params_).name;
  for (const ShearPath& other : shear_paths()) {
    if (path == other.name) continue;
    for (const ParamSpec& k : other.keys())
      if (params_.given(k.name))
        throw InputError(scene.scene_file, "biaxial_protocol." + k.name,
                         "applies to shear_path = \"" + std::string(other.name) + "\" only (this run's path is \"" +
                             path + "\"): set shear_path, or drop " + k.name);
  }
}

namespace {
constexpr double inf = 1e300;

// The boundary, the stage window and stage compact.
std::vector<ParamSpec> boundary_and_compact_keys() {
  return {
      choice("boundary", "periodic", {"periodic", "walls", "circular"},
             "periodic cell driven by its velocity gradient; the box of walls left/right/bottom/top; or circular: an "
             "open disc of grains (no [cell], no [[wall]]; [assembly] region = \"circle\") whose outer layer moves with "
             "v = L (x - c), the stress being the Love average over an interior measurement circle"),
      choice("start_stage", "compact", {"compact", "equilibrate", "consolidate", "shear"},
             "first stage to run (e.g. consolidate or shear when starting --from a saved state)"),
      choice("end_stage", "shear", {"compact", "equilibrate", "consolidate", "shear"},
             "last stage to run: the run stops when it ends on its criterion (e.g. equilibrate for a preparation run, "
             "whose state a shear run starts --from)"),
      integer("check_interval", 100, 1, 1e12, "steps between checks of the unbalanced-force criteria (O(N) each)"),
      integer("stiffness_interval", 1, 1, 1e12, "steps between updates of the servo's stiffness estimate (O(contacts))"),
      positive("compact_rate", "1/s", 2.0, "stage 1: isotropic compression strain rate of both axes"),
      integer("compact_steps", 200000, 0, 1e12, "stage 1: step cap"),
      optional_number("compact_p", "Pa", 0.0, inf, "stage 1: stop when the mean Love stress reaches this"),
      optional_number("compact_solid_fraction", "-", 0.0, 1.0, "stage 1: stop when the solid fraction reaches this"),
      optional_number("compact_volume", "m^2", 0.0, inf,
                      "stage 1: compress (or expand) the periodic cell or the wall box to this area (m^2 per unit "
                      "thickness) and end exactly on it: the paper's fixed strain, one volume for every series of one "
                      "assembly (not with compact_p / compact_solid_fraction, nor boundary = \"circular\"). The rate "
                      "falls linearly with the mean stress to a tenth of compact_rate at compact_p_max; the last step "
                      "is cut to land on the volume"),
      optional_number("compact_p_max", "Pa", 0.0, inf,
                      "stage 1 with compact_volume: the mean Love stress at which the series is taken to have jammed "
                      "looser than the target, which fails the stage with the volume it reached (absent = sigma0)"),
      optional_number("compact_mu", "-", 0.0, 100.0, "stage 1: inter-element friction (absent = the law's mu)"),
  };
}

// Stages equilibrate, consolidate and shear.
std::vector<ParamSpec> later_stage_keys() {
  return {
      number("equilibrate_unbalanced", "-", 0.01, 0.0, 1.0,
             "stage 2: unbalanced-force ratio to reach; 0 = relax for equilibrate_steps (the count is the criterion)"),
      integer("equilibrate_steps", 50000, 0, 1e12, "stage 2: step cap"),
      optional_number("equilibrate_mu", "-", 0.0, 100.0, "stage 2: friction (absent = the law's mu)"),
      boolean("allow_unjammed_equilibrium", false,
              "stage 2 may end unjammed (coordination below 1: a fast compaction unjams at zero strain rate and "
              "stage 3 closes the packing again) without making the run invalid; false: that end is a degenerate state"),
      positive("sigma0", "Pa", 1e6, "stages 3-4: isotropic confining stress (paper: 0.1-4 MPa)"),
      positive("consolidate_tolerance", "-", 0.01, "stage 3: |sigma_ii / sigma0 - 1| to reach on both axes"),
      number("consolidate_unbalanced", "-", 0.01, 0.0, 1.0, "stage 3: unbalanced-force ratio to reach as well"),
      integer("consolidate_steps", 200000, 0, 1e12, "stage 3: step cap"),
      integer("consolidate_hold", 3, 1, 1e9, "stage 3: consecutive checks that must meet the criteria"),
      positive("consolidate_max_rate", "1/s", 1.0, "stage 3: rate limit of the servo while consolidating (slow, quasi-static approach)"),
      optional_number("consolidate_mu", "-", 0.0, 100.0, "stage 3: friction (absent = the law's mu)"),
      positive("shear_rate", "1/s", 0.5,
               "stage 4: axial compression strain rate; keep I = rate d sqrt(rho/sigma0) < 1e-3 (printed)"),
      number("shear_strain", "-", 0.2, 0.0, 2.0, "stage 4: axial strain (log, from the start of shear) that ends the test",
             true),
      optional_number("shear_mu", "-", 0.0, 100.0, "stage 4: friction (absent = the law's mu)"),
  };
}

// The servo, the stress reading and the circular specimen.
std::vector<ParamSpec> servo_and_circular_keys() {
  return {
      number("servo_gain", "-", 0.8, 0.0, 1.0, "servo: fraction of the stress error removed per step by the stiffness estimate",
             true),
      optional_number("servo_integral_gain", "-", 0.0, 1.0, "servo: per-step integral gain (absent = servo_gain^2/4)"),
      positive("servo_max_rate", "1/s", 20.0,
               "stage 4: largest |lateral strain rate| the servo may impose (rate limit; reached only in stress drops); "
               "circular: absent = 4 * shear_rate"),
      boolean("kinetic_stress", false, "add the kinetic term (1/A) sum m v (x) v to the stress the servo reads"),
      choice("wall_stress", "wall_force", {"wall_force", "love"},
             "walls: the servo reads the wall force / length (default) or the Love stress of the box"),
      number("circular_layer", "d_max", 1.0, 0.0, 20.0,
             "circular: driven outer layer = grains whose centroid lies beyond R - circular_layer * d_max (R: outer "
             "radius of the grains, d_max: largest area-equivalent diameter), selected when compaction ends",
             true),
      number("circular_margin", "d_max", 1.0, 0.0, 20.0,
             "circular: measurement circle radius = R - (circular_layer + circular_margin) * d_max (grain centroids "
             "inside it; the affine image of that circle once sheared)"),
      positive("circular_servo_time", "-", 20.0,
               "circular: time constant of the servo's outer loop (the interior stress, which answers the boundary "
               "only after the waves cross it) in units of the specimen's wave transit time R / sqrt(E / rho)"),
  };
}
}  // namespace

std::vector<ParamSpec> BiaxialProtocol::param_specs() {
  std::vector<ParamSpec> specs;
  for (auto part : {&boundary_and_compact_keys, &later_stage_keys, &servo_and_circular_keys, &shear_path_specs})
    for (ParamSpec& k : part()) specs.push_back(std::move(k));
  return specs;
}

}  // namespace clump2d
