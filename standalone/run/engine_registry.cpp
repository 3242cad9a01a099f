#include "run/engine_registry.hpp"

#include "plugin/registry.hpp"
#include "protocols/protocol_registry.hpp"

namespace clump2d {

// Effects first, then protocols: the order `clump2d help` and the "valid engines" messages list
// (the same as when one table held every row, with biaxial_protocol last).
const std::vector<EngineInfo>& engine_registry() {
  static const std::vector<EngineInfo> rows = [] {
    std::vector<EngineInfo> all = effect_rows();
    const std::vector<EngineInfo>& protocols = protocol_rows();
    all.insert(all.end(), protocols.begin(), protocols.end());
    return all;
  }();
  return rows;
}

const EngineInfo* find_engine(std::string_view name) {
  for (const EngineInfo& row : engine_registry())
    if (name == row.name) return &row;
  return nullptr;
}

}  // namespace clump2d
