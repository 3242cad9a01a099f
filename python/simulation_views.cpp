// The Simulation's views and copies of the scene: numpy views of the grain and element arrays
// (no copy; they follow the scene), and copies of the contact network and the walls.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "module_arrays.hpp"
#include "run/contact_network.hpp"
#include "scene_lock.hpp"
#include "simulation.hpp"

namespace clump2d::py_module {

namespace py = pybind11;

py::dict Simulation::grains(py::handle self) {
  const SceneLock hold(lock_);
  auto& g = loaded_.scene.grains;
  py::dict d;
  d["x"] = view(g.x, self, false);
  d["y"] = view(g.y, self, false);
  d["theta"] = view(g.theta, self, false);
  // Velocities may be set (as YADE's state.vel): the integrator reads them at the next step. In a
  // periodic cell they are the fluctuation part. The change of kinetic energy a write makes is
  // booked as user work in the energy ledger before the next step (Simulation::book_user_work).
  d["vx"] = view(g.vx, self, true);
  d["vy"] = view(g.vy, self, true);
  d["omega"] = view(g.omega, self, true);
  d["fx"] = view(g.fx, self, false);
  d["fy"] = view(g.fy, self, false);
  d["torque"] = view(g.torque, self, false);
  d["mass"] = view(g.mass, self, false);
  d["inertia"] = view(g.inertia, self, false);
  d["area"] = view(g.area, self, false);
  d["blocked"] = view(g.blocked, self, false);
  d["first_element"] = view(g.first_element, self, false);
  d["element_count"] = view(g.element_count, self, false);
  d["type"] = view(g.type, self, false);
  return d;
}

py::dict Simulation::elements(py::handle self) {
  const SceneLock hold(lock_);
  auto& e = loaded_.scene.elements;
  py::dict d;
  d["x"] = view(e.wx, self, false);
  d["y"] = view(e.wy, self, false);
  d["r"] = view(e.radius, self, false);
  d["grain"] = view(e.grain, self, false);
  d["ox"] = view(e.ox, self, false);
  d["oy"] = view(e.oy, self, false);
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
  for (const Wall& w : loaded_.scene.walls) {
    py::dict one;
    one["point"] = py::make_tuple(w.point.x, w.point.y);
    one["normal"] = py::make_tuple(w.normal.x, w.normal.y);
    one["velocity"] = py::make_tuple(w.velocity.x, w.velocity.y);
    one["force"] = py::make_tuple(w.force.x, w.force.y);
    d[py::str(w.name)] = one;
  }
  return d;
}

}  // namespace clump2d::py_module
