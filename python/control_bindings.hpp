// The control calls' bindings (control_bindings.cpp), added to the Simulation class.
#pragma once

#include <pybind11/pybind11.h>

#include "simulation.hpp"

namespace clump2d::py_module {

void bind_control(pybind11::module_& m, pybind11::class_<Simulation>& cls);

}  // namespace clump2d::py_module
