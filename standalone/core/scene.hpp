// The Scene: every piece of simulation state, reachable from the Scene& each engine is given.
//
// Layout follows the hot/cold split of Box2D v3: per-grain and per-element state in structure-of-
// arrays form (contiguous doubles the kernels stream through), contacts as one contiguous vector of
// small structs that the contact law reads and writes in one pass. Nothing here is allocated per
// step: vectors are sized when the scene is built or the collider rebuilds, and keep their capacity.
//
// Units and the 2-D convention: SI throughout, and every extensive quantity is per unit thickness
// of the 2-D slab (the scene's `thickness` t only converts to totals for reports and for 3-D codes):
// mass kg/m, polar inertia kg m^2/m = kg m, force N/m, torque N m/m = N, stiffness (N/m)/m = N/m^2,
// energy J/m. With t = 1 m (the default and the seed paper's convention) the per-unit-thickness and
// the total values are the same numbers, so the paper's kn = 2.45e9 N/m is entered as is.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/math2.hpp"

namespace clump2d {

class Engine;

// GrainArrays::blocked holds two different things in one byte (one byte per grain in the state
// file, the VTK "blocked" field and the export, so old files and outputs stay as they are):
// - bits 0-2, the blocked freedoms: x, y translation and rotation move at the prescribed velocity
//   (the integrator does not change them; kBlockedX, kBlockedY, kBlockedRotation);
// - bit 3, the collider exclusion, which blocks no freedom: the collider makes no element pairs
//   between two grains that both carry it (LIGGGHTS' neigh_modify exclude group G G); each still
//   touches every other grain. A protocol that prescribes the motion of a group of grains sets it
//   on them (circular_specimen.cpp: the driven outer ring, whose mutual springs would only store
//   the prescribed strain).
// Read them through blocked_freedoms() and no_mutual_contacts(), never as the whole byte.
constexpr std::uint8_t kBlockedX = 1, kBlockedY = 2, kBlockedRotation = 4;
constexpr std::uint8_t kBlockedTranslation = kBlockedX | kBlockedY;
constexpr std::uint8_t kBlockedFreedoms = kBlockedTranslation | kBlockedRotation;
constexpr std::uint8_t kNoMutualContacts = 8;  // the collider exclusion bit

// The freedoms a grain's blocked byte blocks (bits 0-2), without the collider exclusion.
constexpr std::uint8_t blocked_freedoms(std::uint8_t blocked) { return blocked & kBlockedFreedoms; }
// Whether a grain's blocked byte carries the collider exclusion (bit 3).
constexpr bool no_mutual_contacts(std::uint8_t blocked) { return (blocked & kNoMutualContacts) != 0; }
// Whether the collider skips the element pairs between two grains: both carry the exclusion.
constexpr bool mutually_excluded(std::uint8_t a, std::uint8_t b) { return (a & b & kNoMutualContacts) != 0; }

// Per-grain state (a grain is one rigid clump of circular elements; index = grain id).
struct GrainArrays {
  std::vector<double> x, y;           // centroid of the disc union, m
  std::vector<double> theta;          // orientation, rad
  std::vector<double> vx, vy;         // centroid velocity, m/s (fluctuation part in a periodic cell)
  std::vector<double> omega;          // spin, rad/s
  std::vector<double> fx, fy;         // force, N/m (reset each step)
  std::vector<double> torque;         // torque about the centroid, N m/m (reset each step)
  std::vector<double> mass;           // kg/m  (rho * union area)
  std::vector<double> inertia;        // kg m^2/m (rho * polar moment of the union about its centroid)
  std::vector<double> inv_mass;       // 1/(kg/m); 0 where translation is blocked
  std::vector<double> inv_inertia;    // 1/(kg m); 0 where rotation is blocked
  std::vector<double> area;           // m^2, exact area of the disc union (cold: solid fraction)
  std::vector<std::uint8_t> blocked;  // bits 0-2: blocked x, y, rotation; bit 3: the collider exclusion (above)
  std::vector<int> first_element;     // elements of grain g are [first_element[g], first_element[g]+element_count[g])
  std::vector<int> element_count;
  std::vector<int> type;              // index into Scene::grain_type_names, -1 for a grain given element by element

  std::size_t size() const { return x.size(); }
};

// Per-element state (a circular element belongs to exactly one grain).
struct ElementArrays {
  std::vector<int> grain;       // owning grain
  std::vector<double> ox, oy;   // centre offset in the grain's body frame (origin at centroid), m
  std::vector<double> radius;   // m
  std::vector<double> wx, wy;   // world centre, m; derived from the grain after every position update

  std::size_t size() const { return grain.size(); }
};

// An infinite straight wall: the half-plane behind `point` opposite to `normal` is solid.
// Walls are bodies of infinite mass whose velocity is prescribed or set by a servo each step.
struct Wall {
  std::string name;
  Vec2 point;           // a point on the wall line, m
  Vec2 normal;          // unit normal pointing into the granular domain
  Vec2 velocity;        // m/s
  Vec2 force;           // force the grains exert on the wall this step, N/m
};

// An element pair the collider found within interaction range (+ skin): who, which image, whether
// the elements touch, and the force of the last law evaluation (what every reader of a contact
// needs: the stress, the unbalanced force, the dashpot's no-tension limit, outputs). What a law keeps
// between steps (its springs) is not here but in its own named history values (PairHistoryLayout,
// Scene::pair_history). 32 bytes, aligned to 32: two records a cache line, never split.
struct alignas(32) ElementPair {
  int a = 0, b = 0;                 // element indices, a < b, different grains
  std::int16_t image_x = 0;         // periodic image of b: separation = x_b + H*(image) - x_a
  std::int16_t image_y = 0;
  std::uint32_t touching = 0;       // 1 while the elements overlap
  double normal_force = 0.0;        // last normal force on b along n, N/m (per unit thickness)
  double shear_force = 0.0;         // last tangential force on b along t = perp(n), N/m
};

// The hot part of an ElementPair, 16 bytes, in a parallel array (Scene::pair_keys): what the pair
// passes scan for every candidate. ~90 % of the candidates are apart in a dense assembly; scanning
// these instead of the records halves the pass's streamed bytes, and the records and histories are
// touched only for active pairs. Same fields and layout as the first 16 bytes of ElementPair;
// `touching` is kept equal to the record's by the laws (they write both).
struct PairKey {
  int a = 0, b = 0;          // element indices, as ElementPair
  std::int16_t image_x = 0;  // periodic image of b, as ElementPair
  std::int16_t image_y = 0;
  std::uint32_t touching = 0;
};
static_assert(sizeof(PairKey) == 16, "PairKey: 16 bytes, four per cache line");
static_assert(sizeof(ElementPair) == 32, "ElementPair: 32 bytes, two per cache line");

// What happens to a history value when its pair is turned round (a <-> b), as code that renumbers
// elements must to keep a < b: a component of a vector on b, or of the normal n, changes sign; a
// scalar along t = perp(n) does not (the force on the new b and t both flip).
enum class HistoryFlip : std::uint8_t { keep, negate };

// One value a law keeps per contact between steps (LAMMPS' size_history: the law declares them).
struct HistorySlot {
  std::string name;  // "<engine type>.<name>", unique in the scene (state files save it by name)
  HistoryFlip flip = HistoryFlip::keep;
  std::string unit;
};

// The scene's history values per pair: every listed engine's slots, in engine order. Pair i's
// values are Scene::pair_history[i * stride() + offset], element-wall pair w's
// Scene::wall_pair_history[w * stride() + offset], offset being the engine's
// (Engine::history_offset).
struct PairHistoryLayout {
  std::vector<HistorySlot> slots;
  std::size_t stride() const { return slots.size(); }
  int find(const std::string& name) const;  // slot index, or -1
};

// Turns pair p round (a <-> b), its history row h with it (the layout's flip rules): seen from the
// other element the periodic image changes sign. shear_force (along t) keeps its sign.
void flip_pair(ElementPair& p, double* h, const PairHistoryLayout& layout);

struct Scene;
// Sorts the element pairs into (a, b) order and the wall pairs into (wall, element) order, each
// history row with its pair (for code that renumbers or builds the lists).
void sort_pairs(Scene& s);

// An element near a wall (the wall is body "a"); the law's history as for element pairs.
struct WallPair {
  int element = 0;
  int wall = 0;
  std::uint32_t touching = 0;
  std::uint32_t pad = 0;
  double normal_force = 0.0, shear_force = 0.0;  // N/m, as ElementPair
};

// The orders of the candidate lists. Element-wall pairs are kept by (wall, element). Element pairs
// are kept by (a, b) within each of two parts: the collider puts the pairs touching at its rebuild
// first and the others after them (their records, written every step, are then one stream; see
// verlet_collider.cpp), and code that builds or renumbers a list (state preparation, tiling,
// spatial order) may give it in (a, b) order alone. The pair passes add contributions in list
// order, and the carry-over of history at a rebuild merges each ascending run of the old list.
inline bool pair_order_less(const ElementPair& l, const ElementPair& r) { return l.a != r.a ? l.a < r.a : l.b < r.b; }
inline bool wall_pair_order_less(const WallPair& l, const WallPair& r) {
  return l.wall != r.wall ? l.wall < r.wall : l.element < r.element;
}
// (a, b) as one number, for comparisons in the pair order (element indices are >= 0).
inline std::uint64_t pair_order_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}
// End of the first ascending run of a pair list: the collider's touching part, or the whole list.
std::size_t first_pair_run_end(const std::vector<ElementPair>& pairs);

// Calls f(index) for every pair of the list in (a, b) order, merging its parts [0, split) and
// [split, n) (split = first_pair_run_end(pairs), or the value kept with the pair keys).
template <class F>
void for_each_pair_index_in_order(const std::vector<ElementPair>& pairs, std::size_t split, F&& f) {
  const std::size_t n = pairs.size();
  std::size_t i = 0, j = split;
  while (i < split || j < n) {
    if (j >= n || (i < split && pair_order_less(pairs[i], pairs[j]))) f(i++);
    else f(j++);
  }
}

// Calls f(const ElementPair&) on every pair of the list in (a, b) order, merging its two parts. A
// sum over the pairs is then the same whenever the collider last rebuilt (restarts stay
// byte-identical); the pair passes add in this order too.
template <class F>
void for_each_pair_in_order(const std::vector<ElementPair>& pairs, F&& f) {
  for_each_pair_index_in_order(pairs, first_pair_run_end(pairs), [&](std::size_t i) { f(pairs[i]); });
}

// The periodic cell: columns of h are the edge vectors (m). The mean velocity gradient L (1/s)
// moves every grain affinely (x_dot = L x + v_fluctuation) and deforms the cell: h_dot = L h.
struct Cell {
  bool periodic = false;
  Mat2 h = Mat2::zero();
  Mat2 h_initial = Mat2::zero();
  Mat2 velocity_gradient = Mat2::zero();
  double area() const { return h.det(); }
};

// Energy bookkeeping, J/m (per unit thickness), cumulative since the start of the run. Each engine
// adds what it does; the balance boundary_work + gravity_work + user_work = elastic + kinetic + dissipations
// holds to the integrator's accuracy and is checked by tests.
struct EnergyLedger {
  double boundary_work = 0.0;        // work of walls and of the cell deformation on the grains
  double gravity_work = 0.0;
  double friction_dissipation = 0.0; // Coulomb slip
  double viscous_dissipation = 0.0;  // global mass-proportional damping
  double local_damping_dissipation = 0.0;
  double dashpot_dissipation = 0.0;
  // Work done on the grains from outside the engines: velocities written between steps (the Python
  // module's writeable views, a callback), booked as the change of kinetic energy they make. The
  // CLI never edits the state, so it stays 0 there; the state file's ledger section does not carry
  // it (the Python module keeps it in the runner's section).
  double user_work = 0.0;
  double initial = 0.0;  // kinetic + elastic energy at the start of the run (a closed system keeps it)
};

// Stiffness of the listed contact laws, for the critical timestep (N/m^2 per unit thickness).
struct StiffnessHint {
  double kn = 0.0;
  double ks = 0.0;
  // rolling_resistance's moment spring, kr = kr_factor * ks * R^2 per contact (N m/m per rad),
  // R = r_a r_b / (r_a + r_b) (a wall: R = r); 0 when no moment spring is listed.
  double kr_factor = 0.0;
};

struct Scene {
  // Provenance.
  std::string scene_file;
  std::string scene_hash;  // SHA-256 of the scene file bytes
  std::uint64_t seed = 0;

  // Global settings.
  double thickness = 1.0;  // m, for totals and 3-D mappings only
  double density = 0.0;    // kg/m^3, default for grains
  double dt = 0.0;         // s
  // [scene] allow_unstable_dt: a timestep above the stability limit is intended (stability tests);
  // without it the integrator and critical_timestep refuse one at setup.
  bool allow_unstable_dt = false;
  double time = 0.0;       // s
  std::int64_t step = 0;
  std::int64_t max_steps = 0;

  GrainArrays grains;
  ElementArrays elements;
  std::vector<Wall> walls;
  Cell cell;

  std::vector<ElementPair> pairs;
  std::vector<WallPair> wall_pairs;
  bool pairs_valid = false;  // false forces the collider to rebuild (after a restart, a wrap, ...)
  // The laws' history values of each pair, row i = pair i (PairHistoryLayout), kept in step with
  // `pairs` and `wall_pairs` by whoever builds or reorders them (the collider, state loading,
  // renumbering, tiling).
  PairHistoryLayout history_layout;
  std::vector<double> pair_history;
  std::vector<double> wall_pair_history;
  double* pair_history_row(std::size_t i) { return pair_history.data() + i * history_layout.stride(); }
  double* wall_pair_history_row(std::size_t i) { return wall_pair_history.data() + i * history_layout.stride(); }
  // Builds history_layout from the engines' history_slots() and gives each engine its offset; the
  // rows are resized (zero-filled) to the lists. Idempotent; called before anything needs rows.
  void ensure_history_layout();

  // The pair passes' compact mirror of `pairs` (PairKey), rebuilt from `pairs` whenever it may be
  // stale: the collider rebuilds it with the list; code that replaces or edits `pairs` otherwise
  // (state loading, tiling, tests) calls pairs_changed(). As a second guard a pass also resyncs
  // when the list's buffer or size differ from those the keys were made from
  // (ensure_pair_keys()), so a list swapped in without the call is caught as well.
  std::vector<PairKey> pair_keys;
  // Indices of the pairs whose key is touching, in (a, b) order of their pairs; rebuilt with the
  // keys and by every pass that may change `touching` (run_pair_pass), so that a pass over the
  // touching pairs alone (the contact dashpot) needs no scan of the keys.
  std::vector<std::uint32_t> touching_pairs;
  // first_pair_run_end(pairs) when the keys were made: the passes merge [0, split) and [split, n).
  std::size_t pair_keys_split = 0;
  void pairs_changed() { ++pairs_version_; }
  void sync_pair_keys();  // O(pairs): rebuilds pair_keys from pairs
  void ensure_pair_keys() {
    if (pair_keys_source_ != pairs.data() || pair_keys.size() != pairs.size() ||
        pair_keys_version_ != pairs_version_)
      sync_pair_keys();
    if (pair_history.size() != pairs.size() * history_layout.stride()) check_pair_history();
  }
  // The history rows of a list built without them (a test's hand-made pairs) start at zero; rows
  // present but out of step with the list are a bug of the code that edited it: std::logic_error.
  void check_pair_history();

  // The sum over touching element pairs of f (on b) (x) l (branch from grain a's centroid to grain
  // b's image centroid), N m/m, accumulated by the contact law each step for the Love stress and
  // the cell's work, plus -f (x) arm (arm = contact point - centroid) for element-wall contacts so
  // that a wall box's Love stress is complete; reset with the forces.
  Mat2 contact_virial = Mat2::zero();
  // The stress servo's stiffness estimate, summed by the spring laws over touching element pairs
  // in the same pass (no second pass over the contacts): (kn n_x^2 + ks n_y^2) l_x^2 and
  // (kn n_y^2 + ks n_x^2) l_y^2 with l the branch vector, N/m per unit thickness; divided by the
  // cell area it is d(sigma_ii)/d(eps_ii) of an affine strain (biaxial_measure.hpp). Reset with
  // the forces.
  Vec2 axis_stiffness_sum{0.0, 0.0};
  // The same sums with the contact dashpots' coefficients cn, ct (N s/m^2) in place of kn, ks, added
  // by contact_dashpot: the viscous stress per unit strain rate of each axis times the area, N s/m.
  // The servo sizes its step on the elastic plus this viscous response (biaxial_measure.hpp): with
  // the elastic one alone its loop gain grew as 1/dt and the lateral rate alternated sign each step
  // at small safety factors. Reset with the forces.
  Vec2 axis_viscosity_sum{0.0, 0.0};
  // Whether the laws and dashpots accumulate the two sums above: set by a protocol that reads them
  // (biaxial_protocol's servo) at setup; without it the passes skip those terms (no cost).
  bool axis_sums_requested = false;
  // The collider's pair range, 2 r_max + skin (m), set at its setup (0 without a collider): a
  // periodic cell narrower than 3 x this across either pair of edges cannot be binned, so the
  // simple shear without flips checks its lean against it.
  double pair_range = 0.0;
  StiffnessHint stiffness;
  Vec2 gravity;  // m/s^2, set by the gravity engine (zero when none is listed); for the energy ledger
  EnergyLedger energy;
  double elastic_energy = 0.0;  // J/m stored in the contact springs now, summed by the laws each step
  // Kinetic energy at the time t_n of this step's forces, 1/2 m v(n-1/2) . v(n+1/2) (J/m), set by
  // the integrator: the value the ledger balances with elastic_energy (which is at x_n). Leapfrog
  // conserves it plus the spring energy exactly for linear springs; kinetic_energy() of the stored
  // half-step velocities is off by O(omega dt) relative while contacts are loaded.
  double kinetic_centred = 0.0;

  // The domain's width and height (m) at the start of this run (set by the runner, like
  // Cell::h_initial): where the strain columns count from unless a protocol moves that origin
  // (Protocol::strain_reference; strain_reference(scene) in protocols/protocol.hpp).
  Vec2 initial_domain{0.0, 0.0};

  bool stop_requested = false;
  std::string stop_reason;
  double max_overlap_ratio = 0.0;  // largest overlap / smaller radius seen this step (set by laws)
  // Bound on the largest element displacement of the last step (m, set by the integrator; NaN if a
  // velocity went non-finite): the runner's tunnelling guard compares it with the smallest radius.
  double max_step_displacement = 0.0;
  // Grain type names (shape + fidelity) for the provenance of generated assemblies.
  std::vector<std::string> grain_type_names;

  std::vector<std::unique_ptr<Engine>> engines;

  Scene();
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;

  // Appends one grain made of `world_circles` (centres in world coordinates at angle 0). The grain
  // frame is put at the exact disc-union centroid; mass and inertia from the union (overlaps counted
  // once) times `density` (kg/m^3). Returns the grain index.
  int add_grain(const std::vector<struct Circle>& world_circles, double density, int type = -1);

  // Recomputes element world positions of grain g (or all grains) from the grain state.
  void update_element_positions(std::size_t g);
  void update_all_element_positions();

  // Image vector H*(ix, iy) of a periodic image, m (zero when not periodic).
  Vec2 image_offset(int ix, int iy) const {
    return {cell.h.xx * ix + cell.h.xy * iy, cell.h.yx * ix + cell.h.yy * iy};
  }
  void reset_forces();

  double kinetic_energy() const;  // J/m, fluctuation translational + rotational

 private:
  std::uint64_t pairs_version_ = 0;
  std::uint64_t pair_keys_version_ = ~std::uint64_t{0};
  const ElementPair* pair_keys_source_ = nullptr;
};

}  // namespace clump2d
