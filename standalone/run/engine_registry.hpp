// The table of every engine a scene may list: the effects' rows (plugin/registry.cpp) followed by
// the protocols' rows (protocols/protocol_registry.cpp). It is declared here, not in
// core/registry.hpp, because its definition needs both of those layers: a core or effect file that
// called find_engine() would need a higher layer at link time without including one.
#pragma once

#include <string_view>
#include <vector>

#include "core/registry.hpp"

namespace clump2d {

const std::vector<EngineInfo>& engine_registry();
const EngineInfo* find_engine(std::string_view name);

}  // namespace clump2d
