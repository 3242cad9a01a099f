// numpy arrays for the Python module: copies of C++ vectors, and views into the Scene's own
// vectors that keep their owner (the Simulation) alive.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <vector>

#include "core/math2.hpp"

namespace clump2d::py_module {

namespace py = pybind11;

template <class T>
py::array_t<T> to_array(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// (n, 2) array of in-plane vectors.
inline py::array_t<double> to_array(const std::vector<Vec2>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{2}});
  double* d = a.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) {
    d[2 * i] = v[i].x;
    d[2 * i + 1] = v[i].y;
  }
  return a;
}

inline py::array_t<double> mat2(const Mat2& m) {
  py::array_t<double> a({2, 2});
  double* d = a.mutable_data();
  d[0] = m.xx;
  d[1] = m.xy;
  d[2] = m.yx;
  d[3] = m.yy;
  return a;
}

// A view of `v` (no copy) that keeps `owner` alive; read-only unless `writeable`. The vector must
// not reallocate while the view lives (the Scene's per-grain and per-element vectors are sized
// when the scene is read and keep their size).
template <class T>
py::array_t<T> view(std::vector<T>& v, py::handle owner, bool writeable) {
  py::array_t<T> a({static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))}, v.data(), owner);
  if (!writeable) a.attr("setflags")(py::arg("write") = false);
  return a;
}

}  // namespace clump2d::py_module
