// The shear paths a biaxial test's stage 4 may follow, selected by the `shear_path` key. A path is
// a ShearStage subclass (its file pair) and one row in shear_paths.cpp: its name, a line of help,
// its own keys (refused unless the path is selected) and its factory.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/params.hpp"
#include "protocols/shear_stage.hpp"

namespace clump2d {

struct ShearPath {
  const char* name;
  const char* doc;
  std::vector<ParamSpec> (*keys)();
  std::unique_ptr<ShearStage> (*make)(const ParamValues& p, double lateral_max_rate);
};

const std::vector<ShearPath>& shear_paths();
const ShearPath& shear_path(const ParamValues& p);  // the selected one (absent: monotonic)

// The `shear_path` key and every path's own keys, for the protocol's param_specs.
std::vector<ParamSpec> shear_path_specs();

}  // namespace clump2d
