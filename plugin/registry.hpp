// The effects' rows of the engine registry (plugin/registry.cpp), in the order `clump2d help`
// lists them. Scenes look engines up in the combined list of run/engine_registry.hpp, which adds
// the protocols' rows after these; this header is for that join only.
#pragma once

#include <vector>

#include "core/registry.hpp"

namespace clump2d {

const std::vector<EngineInfo>& effect_rows();

}  // namespace clump2d
