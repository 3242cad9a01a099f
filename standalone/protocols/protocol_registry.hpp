// The protocols' rows of the engine registry (protocols/protocol_registry.cpp). They sit a layer
// above the effects (a protocol drives the boundaries the effects act within), so their rows cannot
// live in plugin/registry.cpp; run/engine_registry.cpp appends them to the effects' rows.
#pragma once

#include <vector>

#include "core/registry.hpp"

namespace clump2d {

const std::vector<EngineInfo>& protocol_rows();

}  // namespace clump2d
