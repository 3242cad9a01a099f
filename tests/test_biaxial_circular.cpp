// The circular specimen (biaxial_protocol boundary = "circular", [assembly] region = "circle"):
//  - generation: every grain inside the disc, no overlap, the requested solid fraction; the medium
//    series `from` the high one keeps the centroids; bad key combinations are InputErrors;
//  - validation: a periodic cell or walls with boundary = "circular" are InputErrors naming the key;
//  - one short run of a small specimen (compact, equilibrate, consolidate, shear to 3 %), shared by
//    the checks: the driven layer follows x - c = F (X - c) with F integrated from L (to round-off);
//    the lateral servo holds sigma_xx near sigma0 once settled; the interior Love stress agrees with
//    the boundary-layer (traction) estimate on average; the energy ledger closes within 1 %; the
//    dense specimen dilates.
// The tolerances are stated next to each check, with the values measured when they were set.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/input_error.hpp"
#include "protocols/observables.hpp"
#include "protocols/biaxial_protocol.hpp"
#include "protocols/circular_specimen.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"
#include "shapes/assembly.hpp"
#include "shapes/assembly_circle.hpp"

using namespace clump2d;
namespace fs = std::filesystem;

namespace {

const char* kAssembly = R"(
[assembly]
series = "high"
region = "circle"
count = 160
gsd = [[14.0, 0.0], [22.0, 100.0]]
solid_fraction = 0.5
fidelity = 0.06
min_radius = 0.12
max_circles = 4
seed = 5
)";

std::string scene_text(const std::string& assembly, const std::string& protocol_extra, const std::string& cell = "") {
  return std::string(R"(
[scene]
name = "circular-test"
seed = 5
density = 2000.0
steps = 2000000
output_interval = 500
)") + assembly + cell + R"(
[[engine]]
type = "verlet_collider"

[[engine]]
type = "linear_spring"
kn = 2.45e9
ks = 2.45e9
mu = 0.5

[[engine]]
type = "contact_dashpot"
zeta_n = 0.01
zeta_t = 0.01

[[engine]]
type = "biaxial_protocol"
boundary = "circular"
compact_rate = 5.0
compact_p = 2e5
compact_mu = 0.0
allow_unjammed_equilibrium = true   # the fast compaction unjams at zero strain rate; stage 3 closes it
sigma0 = 1e6
shear_rate = 1.0
shear_strain = 0.03
)" + protocol_extra + R"(
[[engine]]
type = "global_damping"
alpha = 5.0

[[engine]]
type = "leapfrog"

[[engine]]
type = "critical_timestep"
safety = 0.5
interval = 1000
)";
}

BiaxialProtocol* protocol(Scene& s) {
  for (auto& e : s.engines)
    if (auto* p = dynamic_cast<BiaxialProtocol*>(e.get())) return p;
  return nullptr;
}

toml::table parse(const std::string& text) { return toml::parse(text); }

const fs::path kDir = fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "biaxial";

}  // namespace

TEST(BiaxialCircular, GeneratesGrainsInsideTheDisc) {
  const toml::table t = parse(kAssembly);
  const Assembly a = build_assembly(*t["assembly"].as_table(), kDir, "<test>");
  ASSERT_EQ(a.grains.size(), 160u);
  EXPECT_EQ(a.boundary, "circle");
  EXPECT_DOUBLE_EQ(a.cell_x, a.cell_y);
  const DiscCheck inside = check_inside_disc(a);
  EXPECT_EQ(inside.outside, 0) << "largest protrusion " << inside.max_protrusion << " m";
  const OverlapCount oc = count_overlaps(a);
  EXPECT_EQ(oc.pairs, 0);
  // Solid fraction over the disc, not over its bounding square.
  double area = 0.0;
  for (const PlacedGrain& g : a.grains) area += a.types[g.type].area;
  const double r = 0.5 * a.cell_x;
  EXPECT_NEAR(area / (M_PI * r * r), 0.5, 1e-9);
  // Centroids spread over the whole disc: the outermost within one grain of the edge.
  double rmax = 0.0;
  for (const PlacedGrain& g : a.grains) rmax = std::max(rmax, std::hypot(g.x - r, g.y - r));
  EXPECT_GT(rmax, r - 0.03);
}

TEST(BiaxialCircular, MediumSeriesReusesTheHighCentroids) {
  const fs::path dir = fs::temp_directory_path() / "clump2d_circular_from";
  fs::create_directories(dir);
  std::string text = kAssembly;
  text += "save = \"" + (dir / "high.csv").string() + "\"\n";
  const toml::table t = parse(text);
  const Assembly high = build_assembly(*t["assembly"].as_table(), kDir, "<test>");
  write_assembly_csv(high, high.save_to);  // a real run writes it (build_assembly only checks it)
  const toml::table m = parse("[assembly]\nseries = \"medium\"\nfidelity = 0.06\nmin_radius = 0.12\nmax_circles = 4\nfrom = \"" +
                              (dir / "high.csv").string() + "\"\n");
  const Assembly medium = build_assembly(*m["assembly"].as_table(), kDir, "<test>");
  ASSERT_EQ(medium.grains.size(), high.grains.size());
  EXPECT_EQ(medium.boundary, "circle");
  const double s = medium.report.expansion;  // expansion about the disc centre, if any overlap
  const double c = 0.5 * high.cell_x;
  for (std::size_t i = 0; i < high.grains.size(); ++i) {
    EXPECT_NEAR(medium.grains[i].x, c * s + (high.grains[i].x - c) * s, 1e-9);
    EXPECT_NEAR(medium.grains[i].y, c * s + (high.grains[i].y - c) * s, 1e-9);
  }
}

TEST(BiaxialCircular, RejectsBadCombinations) {
  auto key_of = [](const std::string& text) -> std::string {
    try {
      LoadedScene ls = read_scene_text(text, "<bad>", kDir);
      setup_engines(ls.scene);
    } catch (const InputError& e) {
      return e.key();
    }
    return "(no error)";
  };
  // A disc with a periodic cell, or walls: the protocol's boundary key.
  EXPECT_EQ(key_of(scene_text(kAssembly, "", "\n[cell]\nperiodic = true\n")), "biaxial_protocol.boundary");
  EXPECT_EQ(key_of(scene_text(kAssembly, "", "\n[[wall]]\nname = \"w\"\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n")),
            "biaxial_protocol.boundary");
  // ParamSpec bounds.
  EXPECT_EQ(key_of(scene_text(kAssembly, "circular_layer = -1.0\n")), "engine[3].biaxial_protocol.circular_layer");
  EXPECT_EQ(key_of(scene_text(kAssembly, "circular_servo_time = 0.0\n")), "engine[3].biaxial_protocol.circular_servo_time");
  // An empty measurement circle.
  EXPECT_EQ(key_of(scene_text(kAssembly, "circular_layer = 10.0\n")), "biaxial_protocol.circular_margin");
  // region = "circle" is an open disc: no boundary, no aspect.
  std::string with_boundary = kAssembly;
  with_boundary += "boundary = \"walls\"\n";
  EXPECT_EQ(key_of(scene_text(with_boundary, "")), "assembly.boundary");
  std::string with_aspect = kAssembly;
  with_aspect += "aspect = 2.0\n";
  EXPECT_EQ(key_of(scene_text(with_aspect, "")), "assembly.aspect");
}

namespace {

// One run shared by the checks below (about 10 s).
struct RunRecord {
  bool ran = false;
  long long shear_steps = 0;
  double layer_max_dev = 0.0;       // max over steps and layer grains |x - c - F (X - c)| / R
  double servo_max_settled = 0.0;   // max |sxx/sigma0 - 1| over shear after eps_a = 1 %
  double servo_mean = 0.0;          // mean over all shear steps
  double love_p_mean = 0.0, boundary_p_mean = 0.0;  // means over shear steps, Pa
  double energy_error = 0.0;        // runner's energy_error at the end
  double eps_v_final = 0.0, eps_a_final = 0.0;
  int layer_grains = 0;
  long long layer_contacts_at_selection = 0;  // touching pairs between two layer grains when selected
  long long layer_pairs_later = 0;            // max over later checks of candidate pairs inside the layer
  double seconds = 0.0;
};

// Element pairs (touching only, or all candidates) whose two grains are both in the driven layer.
long long pairs_inside_layer(const Scene& s, const CircularSpecimen& sp, bool touching_only) {
  long long n = 0;
  for (const ElementPair& q : s.pairs)
    if ((!touching_only || q.touching) && sp.in_layer(s, static_cast<std::size_t>(s.elements.grain[q.a])) &&
        sp.in_layer(s, static_cast<std::size_t>(s.elements.grain[q.b])))
      ++n;
  return n;
}

const RunRecord& record() {
  static RunRecord r;
  if (r.ran) return r;
  r.ran = true;
  const auto t0 = std::chrono::steady_clock::now();
  LoadedScene ls = read_scene_text(scene_text(kAssembly, ""), "<circular-run>", kDir);
  Scene& s = ls.scene;
  setup_engines(s);
  BiaxialProtocol* p = protocol(s);
  if (!p) return r;
  std::vector<long long> scratch;
  std::vector<double> X, Y;  // layer reference positions (relative to c) when the layer was selected
  Mat2 F0;
  double sum_err = 0.0, sum_love = 0.0, sum_boundary = 0.0;
  while (!s.stop_requested && s.step < s.max_steps) {
    const bool had_layer = p->specimen().selected;
    advance(s, 1);
    const CircularSpecimen& sp = p->specimen();
    if (sp.selected && !had_layer) {
      // Positions now are after this step's drift: F already includes it.
      F0 = sp.F;
      X.assign(s.grains.size(), 0.0);
      Y.assign(s.grains.size(), 0.0);
      const Mat2 inv = sp.F.inverse();
      for (std::size_t g = 0; g < s.grains.size(); ++g) {
        const Vec2 x = inv * Vec2{s.grains.x[g] - sp.centre.x, s.grains.y[g] - sp.centre.y};
        X[g] = x.x;
        Y[g] = x.y;
      }
      r.layer_grains = sp.layer_grains;
      // The pair list is still the one this step's forces came from (the collider drops the
      // layer's inner contacts at its next rebuild).
      r.layer_contacts_at_selection = pairs_inside_layer(s, sp, true);
    }
    if (sp.selected && !X.empty() && s.step % 97 == 0) {
      r.layer_pairs_later = std::max(r.layer_pairs_later, pairs_inside_layer(s, sp, false));
      for (std::size_t g = 0; g < s.grains.size(); ++g) {
        if (!sp.in_layer(s, g)) continue;
        const Vec2 want = sp.F * Vec2{X[g], Y[g]};
        const double dev = std::hypot(s.grains.x[g] - sp.centre.x - want.x, s.grains.y[g] - sp.centre.y - want.y);
        r.layer_max_dev = std::max(r.layer_max_dev, dev / sp.radius);
      }
    }
    if (current_stage(s).index == BiaxialProtocol::Shear) {
      const Observation o = observe(s, scratch);
      const double err = std::fabs(o.sxx / 1e6 - 1.0);
      sum_err += err;
      if (o.eps_a >= 0.01) r.servo_max_settled = std::max(r.servo_max_settled, err);
      sum_love += o.p;
      sum_boundary += 0.5 * (o.sxx_wall + o.syy_wall);
      ++r.shear_steps;
      r.eps_v_final = o.eps_v;
      r.eps_a_final = o.eps_a;
    }
  }
  if (r.shear_steps > 0) {
    r.servo_mean = sum_err / static_cast<double>(r.shear_steps);
    r.love_p_mean = sum_love / static_cast<double>(r.shear_steps);
    r.boundary_p_mean = sum_boundary / static_cast<double>(r.shear_steps);
  }
  const EnergyLedger& e = s.energy;
  const double in = e.initial + e.boundary_work + e.gravity_work;
  const double out = s.elastic_energy + s.kinetic_centred + e.friction_dissipation + e.viscous_dissipation +
                     e.local_damping_dissipation + e.dashpot_dissipation;
  r.energy_error = (in - out) / std::max(std::fabs(in), std::fabs(out));
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("circular run: %d layer grains, %lld shear steps, %.1f s; layer dev %.2e R; servo mean %.3f %%, max after "
              "1 %% %.3f %%; p love %.4g Pa, p boundary %.4g Pa; energy error %.2e; eps_v %.4f at eps_a %.4f\n",
              r.layer_grains, r.shear_steps, r.seconds, r.layer_max_dev, 100 * r.servo_mean, 100 * r.servo_max_settled,
              r.love_p_mean, r.boundary_p_mean, r.energy_error, r.eps_v_final, r.eps_a_final);
  return r;
}

}  // namespace

// The circle's lateral servo is limited to 4 times the axial rate unless the scene says otherwise
// (at the periodic cell's 20 1/s it falls into a bang-bang cycle with angular grains).
TEST(BiaxialCircular, DefaultLateralRateLimitIsFourTimesTheAxialRate) {
  LoadedScene by_default = read_scene_text(scene_text(kAssembly, ""), "<circular-default>", kDir);
  ASSERT_NE(protocol(by_default.scene), nullptr);
  EXPECT_DOUBLE_EQ(protocol(by_default.scene)->lateral_rate_limit(), 4.0 * 1.0);  // shear_rate = 1 1/s
  LoadedScene given = read_scene_text(scene_text(kAssembly, "servo_max_rate = 20.0\n"), "<circular-given>", kDir);
  ASSERT_NE(protocol(given.scene), nullptr);
  EXPECT_DOUBLE_EQ(protocol(given.scene)->lateral_rate_limit(), 20.0);
}

TEST(BiaxialCircular, RunReachesShear) {
  const RunRecord& r = record();
  ASSERT_GT(r.shear_steps, 1000);
  EXPECT_GT(r.layer_grains, 20);
  EXPECT_NEAR(r.eps_a_final, 0.03, 0.001);
}

TEST(BiaxialCircular, OuterLayerFollowsTheStrainField) {
  // x - c = F (X - c) for every driven grain: the integrator moves them by L (x - c) dt exactly as
  // F is integrated, so only round-off separates them.
  const RunRecord& r = record();
  ASSERT_GT(r.shear_steps, 0);
  EXPECT_LT(r.layer_max_dev, 1e-9);
}

// Two driven grains move as prescribed whatever force they feel: their contact would only store the
// prescribed hoop strain (eps * d of overlap; at 20 % on a 400-grain specimen it blew the run up
// at an overlap of 1.0 r_min). The collider leaves such pairs out once the layer exists.
TEST(BiaxialCircular, NoContactsInsideTheDrivenLayer) {
  const RunRecord& r = record();
  ASSERT_GT(r.shear_steps, 0);
  EXPECT_GT(r.layer_contacts_at_selection, 0) << "the check needs a layer that had inner contacts";
  EXPECT_EQ(r.layer_pairs_later, 0);
}

TEST(BiaxialCircular, LateralServoHoldsSigma3) {
  const RunRecord& r = record();
  ASSERT_GT(r.shear_steps, 0);
  EXPECT_LT(r.servo_mean, 0.05);
  EXPECT_LT(r.servo_max_settled, 0.25);
}

TEST(BiaxialCircular, InteriorLoveAgreesWithBoundaryTractions) {
  // The mean stress of the interior circle and the one the driven layer's tractions give: the same
  // tensor for a homogeneous specimen in equilibrium; here within the scatter of a specimen ~12
  // grains across.
  const RunRecord& r = record();
  ASSERT_GT(r.shear_steps, 0);
  EXPECT_NEAR(r.boundary_p_mean / r.love_p_mean, 1.0, 0.15);
}

TEST(BiaxialCircular, EnergyLedgerCloses) {
  const RunRecord& r = record();
  ASSERT_GT(r.shear_steps, 0);
  EXPECT_LT(std::fabs(r.energy_error), 0.01);
}

TEST(BiaxialCircular, DenseSpecimenDilates) {
  const RunRecord& r = record();
  ASSERT_GT(r.shear_steps, 0);
  EXPECT_GT(r.eps_v_final, 0.0);
}
