// The per-grain fields, one table (as LAMMPS' AtomVec lists an atom's fields once): each vector of
// GrainArrays with its name, unit and the outputs that carry it. The state file, the spatial
// reorder, the grains .vtp frame, the Python views and scene dict and `clump2d export` iterate over
// it, so a field is added here and in GrainArrays (scene.hpp) and follows into all of them.
//
// The table is in GrainArrays' order, which is the order of the state file's grain arrays, of the
// Python dicts and of the export keys (each takes the fields it is marked for). The .vtp frame
// has its own order (vtk.rank), shared with the arrays derived there (grain id, velocity,
// displacement), so that its files stay as they are.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <variant>
#include <vector>

#include "core/scene.hpp"

namespace clump2d {

// Which outputs carry a field (bits of GrainField::outputs). Every field is permuted by the spatial
// reorder and kept by every copy or deletion of grains.
enum GrainOutput : unsigned {
  kGrainState = 1u << 0,        // the state file (the fields not in it are reset on load: forces)
  kGrainPythonView = 1u << 1,   // Simulation.grains: numpy views into the scene
  kGrainPythonWrite = 1u << 2,  // ... and the view may be written (velocities, booked as user work)
  kGrainSceneDict = 1u << 3,    // the Python module's scene dict (clump2d.scene_dict, Simulation.scene())
  kGrainExport = 1u << 4,       // `clump2d export`'s "grains" objects
};

// What a state file's reader requires of a field's values (besides one value per grain).
enum class GrainCheck { none, finite, positive, non_negative };

// How a field shows in the grains .vtp frame: an array named `name` at position `rank` of the
// point data (-1: not written), a scalar or the first/second component of a 2-vector whose other
// component is the table's next/previous field.
struct GrainVtk {
  const char* name = nullptr;
  int rank = -1;
  enum class Part { scalar, vector_x, vector_y } part = Part::scalar;
};

// The ranks of the .vtp arrays vtk_frames.cpp derives instead of reading one field: the grain's
// index, its velocity (the fluctuation plus the cell's mean flow) and its displacement.
constexpr int kVtkRankGrainId = 0, kVtkRankVelocity = 2, kVtkRankDisplacement = 5;

using GrainMember = std::variant<std::vector<double> GrainArrays::*, std::vector<std::uint8_t> GrainArrays::*,
                                 std::vector<int> GrainArrays::*>;

struct GrainField {
  const char* name;  // the state file's "grains.<name>", the Python and export key
  const char* unit;
  GrainMember member;
  unsigned outputs;
  GrainCheck check = GrainCheck::none;
  GrainVtk vtk = {};
};

// The table, in GrainArrays' order.
std::span<const GrainField> grain_fields();

// Calls f with the field's vector in g (std::vector<double|uint8_t|int>&, const when g is).
template <class Grains, class F>
decltype(auto) visit_field(const GrainField& field, Grains& g, F&& f) {
  return std::visit([&](auto member) -> decltype(auto) { return f(g.*member); }, field.member);
}

// True for the field that is g's element layout (first_element: recomputed, not copied, where
// grains are reordered, copied or removed).
bool is_element_layout(const GrainField& field);

}  // namespace clump2d
