// The protocols' rows of the engine registry: one row per protocol a scene may list. To add a
// protocol, write its file pair in standalone/protocols/ and add its row here.
#include "protocols/protocol_registry.hpp"

#include "protocols/biaxial_protocol.hpp"
#include "protocols/simple_shear_protocol.hpp"

namespace clump2d {

const std::vector<EngineInfo>& protocol_rows() {
  static const std::vector<EngineInfo> rows = {
      {"biaxial_protocol", "controller",
       "four-stage biaxial test: compact, equilibrate, consolidate (servo to sigma0), shear at constant axial rate",
       "YADE PeriTriaxController / TriaxialStressController; LIGGGHTS fix deform / fix wall/gran + servo",
       &BiaxialProtocol::param_specs, &make_engine<BiaxialProtocol>},
      {"simple_shear_protocol", "controller",
       "simple shear of the periodic cell by skewing at constant normal stress, with the cell flip for long strains",
       "YADE Peri3dController; LIGGGHTS fix deform xy erate remap v (box flip)", &SimpleShearProtocol::param_specs,
       &make_engine<SimpleShearProtocol>},
  };
  return rows;
}

}  // namespace clump2d
