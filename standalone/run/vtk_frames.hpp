// What a run shows in ParaView: four VTK XML PolyData datasets per frame (core/vtp_file.hpp),
//   elements  a vertex per circular element: radius, grain (Glyph filter, scale by radius)
//   grains    a vertex per grain centroid: velocity, spin, displacement, force, torque, ...
//   contacts  a line per touching element pair (a's centre to b's periodic image) and per
//             element-wall contact (centre to contact point): force vectors, overlap, sliding
//   boundary  a line per wall and the periodic cell's outline
// written at `[scene] vtk_interval` into vtk/ with one .pvd collection per dataset (a time
// series), and at each stage end as the snapshot_<tag>_<dataset>.vtp files. The arrays and their
// units are documented in docs/output-format.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/engine.hpp"
#include "protocols/protocol.hpp"
#include "core/scene.hpp"
#include "core/vtp_file.hpp"

namespace clump2d {

class StateWriter;
class StateReader;

// Each grain's displacement (m) since the strain reference was last set (the start of shear in
// a biaxial test, else the start of the run), unwrapped across the periodic boundary. In a
// periodic cell the image x + H k of a grain moves as a grain does (d/dt (x + H k) = L x + v +
// L H k), so the unwrapped position is x + H(t) K with K the integer wraps since the reference,
// exact at any strain: a sample counts the wraps as the jumps of the reduced coordinate H^-1 x
// since the last sample (sampled every kSampleSteps steps, when a grain's own reduced motion is
// far below 1/2).
// A protocol sets the reference at the start of a step, before anything moves: on the state after
// the previous step (a stage's end, or the run's start). The runner marks those states (mark), and
// the reference is the marked state when it is the previous step's, else the state now.
class GrainDisplacement {
 public:
  static constexpr long long kSampleSteps = 100;
  // Reference = the scene now; also marks it.
  void reset(const Scene& s);
  // A state the reference may be set on at the next step (a stage's end).
  void mark(const Scene& s);
  // Counts the wraps since the last sample; takes the new reference when the strain reference changed.
  void sample(const Scene& s);
  bool due(const Scene& s) const { return s.step % kSampleSteps == 0 || reference_changed(s); }
  // Displacements (m), after a sample at this step.
  std::vector<Vec2> displacements(const Scene& s) const;
  void save(StateWriter& w) const;
  void load(StateReader& r, const Scene& s);

 private:
  struct Positions {
    long long step = -1;
    std::vector<double> x, y, sx, sy;  // positions (m) and reduced coordinates
  };
  static Positions positions(const Scene& s);
  void count_wraps(const Scene& s);
  bool reference_changed(const Scene& s) const {
    const Vec2 now = strain_reference(s);
    return now.x != strain_reference_.x || now.y != strain_reference_.y;
  }
  Vec2 strain_reference_{};
  Positions reference_, last_, marked_;        // last_: the reduced coordinates of the last sample
  std::vector<std::int64_t> wraps_x_, wraps_y_;  // K since the reference
};

// The four datasets of the scene now (displacement: one per grain, or empty for zeros).
PolyData elements_dataset(const Scene& s);
PolyData grains_dataset(const Scene& s, const std::vector<Vec2>& displacement);
PolyData contacts_dataset(const Scene& s);
PolyData boundary_dataset(const Scene& s);

// Writes <stem>_elements.vtp, <stem>_grains.vtp, <stem>_contacts.vtp, <stem>_boundary.vtp.
void write_vtk_frame(const Scene& s, const std::vector<Vec2>& displacement, const std::filesystem::path& stem);

// The time series: frames vtk/<dataset>_<step>.vtp every `interval` steps (0 = none) and the
// collections vtk_<dataset>.pvd beside them, appended after every frame (core/vtp_file.hpp:
// the cost of a frame does not grow with the frames before it) so that an interrupted run leaves
// a complete collection of the frames written so far.
class VtkSeries {
 public:
  VtkSeries(std::filesystem::path run_dir, long long interval) : dir_(std::move(run_dir)), interval_(interval) {}
  bool enabled() const { return interval_ > 0; }
  bool due(long long step) const { return interval_ > 0 && step % interval_ == 0; }
  // A resumed run keeps the frames up to its checkpoint step (later ones are written again). The
  // collections must list exactly the frames a run started at run_start wrote up to `step`, and
  // those frames must exist; else InputError (exit 2), before anything is written.
  void resume(long long step, long long run_start);
  void write(const Scene& s, const std::vector<Vec2>& displacement);

 private:
  std::filesystem::path dir_;
  long long interval_;
  long long last_step_ = -1;
  std::filesystem::path collection(int dataset) const;
  std::vector<PvdEntry> entries_[4];
  std::uintmax_t pvd_bytes_[4] = {0, 0, 0, 0};  // each collection's size as this process wrote it
};

// The names the run writes (clear_run_outputs): vtk_<dataset>.pvd in the run directory, and the
// vtk/ folder's frames.
bool is_vtk_series_file(const std::string& name);
void clear_vtk_frames(const std::filesystem::path& run_dir);

}  // namespace clump2d
