// The registry of shear paths: one row per path (shear_paths.hpp). To add one, write its stage
// (a ShearStage subclass with a static keys() and make()) and add its row here.
#include "protocols/shear_paths.hpp"

#include "protocols/constant_volume_shear.hpp"
#include "protocols/cyclic_shear.hpp"

namespace clump2d {

namespace {
std::vector<ParamSpec> no_keys() { return {}; }
std::unique_ptr<ShearStage> make_monotonic(const ParamValues& p, double lateral_max_rate) {
  return std::make_unique<ShearStage>(p, lateral_max_rate);
}
}  // namespace

const std::vector<ShearPath>& shear_paths() {
  static const std::vector<ShearPath> rows = {
      {"monotonic", "axial compression at shear_rate to shear_strain, the lateral stress held at sigma0", &no_keys,
       &make_monotonic},
      {"constant_volume", "axial compression at shear_rate to shear_strain at constant cell or box area (the lateral "
       "strain follows; periodic and walls), the stress path reported", &ConstantVolumeShear::keys,
       &ConstantVolumeShear::make},
      {"cyclic", "strain-controlled axial cycles 0 -> +cyclic_amplitude -> -cyclic_amplitude -> 0 at shear_rate, "
       "cyclic_cycles times, the lateral stress held at sigma0", &CyclicShear::keys, &CyclicShear::make},
  };
  return rows;
}

const ShearPath& shear_path(const ParamValues& p) {
  const std::string name = p.given("shear_path") ? p.string("shear_path") : "monotonic";
  for (const ShearPath& row : shear_paths())
    if (name == row.name) return row;
  return shear_paths().front();
}

std::vector<ParamSpec> shear_path_specs() {
  std::vector<std::string> names;
  std::string doc = "stage 4's path:";
  for (const ShearPath& p : shear_paths()) {
    names.push_back(p.name);
    doc += std::string(" ") + p.name + " = " + p.doc + ";";
  }
  doc.back() = '.';
  // Absent means monotonic, but the key has no default value: a scene that does not set it keeps the
  // parameter list (summary.json's pipeline, the state's parameters section) it had before paths existed.
  ParamSpec path = choice("shear_path", "monotonic", names, doc + " Absent = monotonic.");
  path.default_string.reset();
  path.optional_no_default = true;
  std::vector<ParamSpec> specs = {path};
  for (const ShearPath& p : shear_paths())
    for (ParamSpec& s : p.keys()) specs.push_back(std::move(s));
  return specs;
}

}  // namespace clump2d
