// The row type of the table of every engine a scene may list. The rows live in plugin/registry.cpp
// (effects) and protocols/protocol_registry.cpp (protocols), one row per engine, written by hand, as
// LAMMPS' gran_sub_mod_register.cpp: no static self-registration, which linkers drop from static
// libraries. The combined table and its lookup are run/engine_registry.hpp (they need both layers).
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "core/engine.hpp"
#include "core/params.hpp"

namespace clump2d {

struct EngineInfo {
  const char* name;         // the scene keyword, equal to the class name in snake_case
  const char* category;     // "collider", "law", "damping", "field", "integrator", "controller", "timestep"
  const char* doc;          // one line
  const char* counterpart;  // the YADE and LIGGGHTS equivalent, one line
  std::vector<ParamSpec> (*params)();
  std::unique_ptr<Engine> (*create)(ParamValues);
};

// The `create` of a row: every engine is constructed from its parsed parameters.
template <class T>
std::unique_ptr<Engine> make_engine(ParamValues p) {
  return std::make_unique<T>(std::move(p));
}

}  // namespace clump2d
