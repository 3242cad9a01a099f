// The Simulation's views and copies of the scene: numpy views of the grain and element arrays
// (no copy; they follow the scene), and copies of the contact network and the walls.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "core/grain_fields.hpp"
#include "module_arrays.hpp"
#include "run/contact_network.hpp"
#include "scene_lock.hpp"
#include "simulation.hpp"

namespace clump2d::py_module {

namespace py = pybind11;

py::dict Simulation::grains(py::handle self) {
  const SceneLock hold(lock_);
  auto& g = loaded_.scene.grains;
  const py::object owner = view_owner(self);
  py::dict d;
  // The viewed fields (core/grain_fields.hpp). Velocities may be set (as YADE's state.vel): the
  // integrator reads them at the next step. In a periodic cell they are the fluctuation part. The
  // change of kinetic energy a write makes is booked as user work in the energy ledger before the
  // next step (Simulation::book_user_work).
  for (const GrainField& f : grain_fields()) {
    if (!(f.outputs & kGrainPythonView)) continue;
    const bool writeable = (f.outputs & kGrainPythonWrite) != 0;
    visit_field(f, g, [&](auto& v) { d[f.name] = view(v, owner, writeable); });
    if (writeable) note_writeable(d[f.name]);
  }
  return d;
}

py::dict Simulation::elements(py::handle self) {
  const SceneLock hold(lock_);
  auto& e = loaded_.scene.elements;
  const py::object owner = view_owner(self);
  py::dict d;
  d["x"] = view(e.wx, owner, false);
  d["y"] = view(e.wy, owner, false);
  d["r"] = view(e.radius, owner, false);
  d["grain"] = view(e.grain, owner, false);
  d["ox"] = view(e.ox, owner, false);
  d["oy"] = view(e.oy, owner, false);
  return d;
}

py::dict Simulation::contacts() {
  const SceneLock hold(lock_);
  const ContactNetwork c = contact_network(loaded_.scene);
  py::dict d;
  d["from"] = to_array(c.from);
  d["to"] = to_array(c.to);
  d["normal"] = to_array(c.normal);
  d["fn"] = to_array(c.fn);
  d["fs"] = to_array(c.fs);
  d["overlap"] = to_array(c.overlap);
  d["friction_limit"] = to_array(c.friction_limit);
  d["sliding"] = to_array(c.sliding);
  d["element_a"] = to_array(c.element_a);
  d["element_b"] = to_array(c.element_b);
  d["grain_a"] = to_array(c.grain_a);
  d["grain_b"] = to_array(c.grain_b);
  d["wall"] = to_array(c.wall);
  return d;
}

py::dict Simulation::walls() {
  const SceneLock hold(lock_);
  py::dict d;
  for (std::size_t i = 0; i < loaded_.scene.walls.size(); ++i) d[py::str(loaded_.scene.walls[i].name)] = wall_state(i);
  return d;
}

}  // namespace clump2d::py_module
