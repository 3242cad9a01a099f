#include "step_count.hpp"

#include <limits>
#include <string>

namespace clump2d::py_module {

namespace py = pybind11;

long long step_count(py::handle n, const char* name) {
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(n.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0)
    throw py::value_error(std::string(name) + " = " + std::string(py::str(index)) +
                          " does not fit the 64-bit step counter (-2**63 .. 2**63 - 1)");
  if (v == -1 && PyErr_Occurred()) throw py::error_already_set();
  return v;
}

long long step_end(long long from, long long n, const char* name) {
  if (n < 0) throw py::value_error(std::string(name) + " = " + std::to_string(n) + ": a step count must be >= 0");
  const long long room = std::numeric_limits<long long>::max() - from;
  if (n > room)
    throw py::value_error(std::string(name) + " = " + std::to_string(n) + " steps after step " + std::to_string(from) +
                          " pass the 64-bit step counter's end (2**63 - 1): at most " + std::to_string(room) +
                          " more steps fit");
  return from + n;
}

long long next_multiple(long long step, long long every, long long end) {
  const long long gap = every - step % every;  // 1 .. every
  return gap > end - step ? end : step + gap;
}

}  // namespace clump2d::py_module
