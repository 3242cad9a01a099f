// Step counts from Python, checked before they are added to the scene's 64-bit step counter: an
// unchecked step + n past 2**63 - 1 wraps negative, and the loop then ends at once with nothing
// done.
#pragma once

#include <pybind11/pybind11.h>

namespace clump2d::py_module {

// An int (or anything with __index__, as a numpy integer) as a long long. TypeError for a
// non-integer (the interpreter's own), ValueError naming `name` when it does not fit 64 bits.
long long step_count(pybind11::handle n, const char* name);
// from + n: ValueError naming `name` when n < 0 or the sum passes 2**63 - 1.
long long step_end(long long from, long long n, const char* name);
// The first multiple of `every` (>= 1) after `step`, or `end` when that comes first; never
// overflows (step <= end).
long long next_multiple(long long step, long long every, long long end);

}  // namespace clump2d::py_module
