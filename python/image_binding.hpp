// clump2d.shapes_from_image (image_binding.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace clump2d::py_module {

void register_image_functions(pybind11::module_& m);

}  // namespace clump2d::py_module
