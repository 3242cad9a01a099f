// The table of every effect a scene may list. The rows live in plugin/registry.cpp (one row per
// effect, written by hand, as LAMMPS' gran_sub_mod_register.cpp): no static self-registration,
// which linkers drop from static libraries.
#pragma once

#include <memory>
#include <string_view>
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

const std::vector<EngineInfo>& engine_registry();
const EngineInfo* find_engine(std::string_view name);

}  // namespace clump2d
