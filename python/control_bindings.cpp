// The Python names of the control calls (simulation_control.cpp, simulation_grains.cpp):
// clump2d.Wall objects with settable fields, Simulation.set_grain, set_param, engines, add_grain,
// remove_grain, write_vtk (docs/python.md, Control).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "control_bindings.hpp"

namespace clump2d::py_module {

namespace py = pybind11;

namespace {

// A wall of a Simulation, by index: reads and writes go through the Simulation (its lock, its
// checks); the object holds the Simulation alive.
struct WallRef {
  py::object sim;
  std::size_t index;
  Simulation& s() const { return sim.cast<Simulation&>(); }
  py::object field(const char* k) const { return s().wall_state(index)[k]; }
};

}  // namespace

void bind_control(py::module_& m, py::class_<Simulation>& cls) {
  py::class_<WallRef>(m, "Wall",
                      "A wall of a Simulation (Simulation.wall(key), Simulation.walls()): point and velocity are settable "
                      "between steps (checked: finite, |coordinate| <= 1e6 m, a speed below the tunnelling limit); normal, "
                      "force (N/m, of the last step) and name are read-only.")
      .def_property_readonly("name", [](const WallRef& w) { return w.field("name"); })
      .def_readonly("index", &WallRef::index)
      .def_property(
          "point", [](const WallRef& w) { return w.field("point"); },
          [](const WallRef& w, py::handle p) { w.s().set_wall(w.index, p, py::none()); },
          "a point on the wall line, m; setting it moves the wall there (the change of the springs' energy is user work)")
      .def_property(
          "velocity", [](const WallRef& w) { return w.field("velocity"); },
          [](const WallRef& w, py::handle v) { w.s().set_wall(w.index, py::none(), v); },
          "m/s; the integrator moves the wall by it every step (a protocol's servo may set it too)")
      .def_property_readonly("normal", [](const WallRef& w) { return w.field("normal"); })
      .def_property_readonly("force", [](const WallRef& w) { return w.field("force"); },
                             "force of the grains on the wall in the last step, N/m")
      .def("__getitem__", [](const WallRef& w, const std::string& k) { return w.field(k.c_str()); })
      .def("__repr__", [](const WallRef& w) { return "<clump2d.Wall " + py::str(w.field("name")).cast<std::string>() + ">"; });

  cls.def(
         "wall",
         [](py::object self, py::handle key) {
           return WallRef{self, self.cast<Simulation&>().wall_index(key)};
         },
         py::arg("key"), "The wall of that index or name, as a clump2d.Wall (IndexError / KeyError when there is none).")
      .def(
          "walls",
          [](py::object self) {
            Simulation& s = self.cast<Simulation&>();
            py::dict d;
            const py::dict state = s.walls();
            std::size_t i = 0;
            for (auto item : state) d[item.first] = WallRef{self, i++};
            return d;
          },
          "The walls by name, as clump2d.Wall objects (w.point, w.velocity settable; w['point'] reads as before).")
      .def(
          "set_grain",
          [](Simulation& s, std::size_t i, py::kwargs fields) {
            double max_overlap = 0.1;
            py::dict values;
            for (auto item : fields) {
              if (py::str(item.first).cast<std::string>() == "max_overlap") max_overlap = item.second.cast<double>();
              else values[item.first] = item.second;
            }
            s.set_grain(i, values, max_overlap);
          },
          py::arg("index"),
          "set_grain(i, x=, y=, theta=, vx=, vy=, omega=, max_overlap=0.1): sets grain i's position (m), angle (rad), "
          "velocity (m/s) and spin (rad/s); fields not given keep their value. Refused (ValueError, nothing changed): a "
          "value not finite or beyond 1e6 m, a position that overlaps another grain or a wall by more than max_overlap x "
          "the smaller element radius, a velocity that steps an element more than half the smallest radius. The energy "
          "it puts in is user work.")
      .def("engines", &Simulation::engine_list, "The engines in the listed order: {index, type, params}.")
      .def("set_param", &Simulation::set_param, py::arg("engine"), py::arg("key"), py::arg("value"),
           "Sets parameter `key` of engine `engine` (its index, or its type) between steps, read as the scene reader "
           "reads it (clump2d.InputError naming engine[i].type.key for an unknown key, a wrong type or a value out of "
           "bounds; a setup that refuses the value, e.g. a timestep above the stability limit, leaves the engines as "
           "they were).")
      .def(
          "add_grain",
          [](Simulation& s, py::object circles, py::object shape, double max_overlap, py::kwargs placement) {
            py::dict d;
            for (auto item : placement) d[item.first] = item.second;
            return s.add_grain(circles, shape, d, max_overlap);
          },
          py::arg("circles") = py::none(), py::arg("shape") = py::none(), py::arg("max_overlap") = 0.1,
          "add_grain(circles=[[x, y, r], ...] | shape=TYPE, x=, y=, angle=, vx=, vy=, omega=, density=): appends a "
          "grain (world circles as [[grain]] elements, or a grain type of the assembly placed at x, y, angle) and "
          "returns its index. Refused (ValueError, nothing changed): invalid circles, an overlap above max_overlap "
          "x the smaller radius, the element limit, a scene with a protocol, a call from a callback.")
      .def("remove_grain", &Simulation::remove_grain, py::arg("index"),
           "Deletes grain `index` with its elements and contacts; later grains move down one index. Views taken before "
           "are frozen (read-only) copies of the arrays before the change.")
      .def("write_vtk", &Simulation::write_vtk, py::arg("dir"),
           "Appends a frame of the state now to the VTK time series in dir (dir/vtk_<dataset>.pvd, dir/vtk/*.vtp: the "
           "run's four datasets, docs/output-format.md). A link, device or pipe in the way is refused (InputError).");
}

}  // namespace clump2d::py_module
