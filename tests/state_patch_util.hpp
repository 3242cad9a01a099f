// The field checks of a loaded state (docs/exit-codes.md, "State files"): a section is saved, one
// value is written at its offset in the section's layout, and the load must refuse it by name.
// Shared by the tests of each engine's section.
#pragma once

#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <string>

#include "core/input_error.hpp"
#include "core/state_io.hpp"

namespace clump2d::test {

// Saves with `save`, writes `value` at byte `offset`, loads with `load`: the refusal's message, or
// "" if the load accepted it.
template <class T>
std::string load_patched(const std::function<void(StateWriter&)>& save, std::size_t offset, T value,
                         const std::function<void(StateReader&)>& load) {
  StateWriter w;
  save(w);
  std::string bytes = w.buffer();
  if (offset + sizeof value > bytes.size()) {
    ADD_FAILURE() << "offset " << offset << " beyond the section (" << bytes.size() << " bytes)";
    return "";
  }
  std::memcpy(bytes.data() + offset, &value, sizeof value);
  StateReader r(bytes, "<patched>");
  try {
    load(r);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace clump2d::test
