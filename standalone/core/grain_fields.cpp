#include "core/grain_fields.hpp"

namespace clump2d {

namespace {

using G = GrainArrays;
using C = GrainCheck;
using P = GrainVtk::Part;
constexpr unsigned kSaved = kGrainState | kGrainPythonView | kGrainSceneDict | kGrainExport;
constexpr unsigned kVelocity = kSaved | kGrainPythonWrite;
constexpr unsigned kForce = kGrainPythonView;  // reset each step: not saved

// The .vtp ranks kVtkRankGrainId, kVtkRankVelocity and kVtkRankDisplacement (0, 2, 5) are the
// arrays vtk_frames.cpp derives.
const std::array<GrainField, 18> kFields{{
    {"x", "m (centroid of the disc union)", &G::x, kSaved, C::finite},
    {"y", "m", &G::y, kSaved, C::finite},
    {"theta", "rad (orientation)", &G::theta, kSaved, C::finite, {"orientation", 1}},
    {"vx", "m/s (fluctuation part in a periodic cell)", &G::vx, kVelocity, C::finite, {"velocity_fluctuation", 3, P::vector_x}},
    {"vy", "m/s", &G::vy, kVelocity, C::finite, {"velocity_fluctuation", 3, P::vector_y}},
    {"omega", "rad/s (spin)", &G::omega, kVelocity, C::finite, {"spin", 4}},
    {"fx", "N/m (force of the last step)", &G::fx, kForce, C::none, {"force", 6, P::vector_x}},
    {"fy", "N/m", &G::fy, kForce, C::none, {"force", 6, P::vector_y}},
    {"torque", "N m/m (about the centroid)", &G::torque, kForce, C::none, {"torque", 7}},
    {"mass", "kg/m", &G::mass, kSaved, C::positive, {"mass", 8}},
    {"inertia", "kg m^2/m (about the centroid)", &G::inertia, kSaved, C::positive},
    {"inv_mass", "1/(kg/m) (0 where translation is blocked)", &G::inv_mass, kGrainState, C::non_negative},
    {"inv_inertia", "1/(kg m) (0 where rotation is blocked)", &G::inv_inertia, kGrainState, C::non_negative},
    {"area", "m^2 (exact area of the disc union)", &G::area, kSaved, C::positive, {"area", 9}},
    {"blocked", "- (bit set of blocked freedoms and flags, scene.hpp)", &G::blocked, kSaved, C::none, {"blocked", 12}},
    {"first_element", "- (index of the grain's first element)", &G::first_element,
     kGrainState | kGrainPythonView | kGrainSceneDict},
    {"element_count", "- (elements of the grain)", &G::element_count, kGrainState | kGrainPythonView | kGrainSceneDict,
     C::none, {"elements", 10}},
    {"type", "- (index into the scene's grain type names, -1 for none)", &G::type, kSaved, C::none, {"type", 11}},
}};

}  // namespace

std::span<const GrainField> grain_fields() { return kFields; }

bool is_element_layout(const GrainField& field) { return field.member == GrainMember{&G::first_element}; }

}  // namespace clump2d
