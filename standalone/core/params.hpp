// Declared parameters of an engine: name, unit, default, bounds and a one-line doc, in one table per
// effect. The same table validates the scene file, fills defaults and prints `clump2d help ENGINE`,
// so a key cannot be documented one way and read another.
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/math2.hpp"

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace clump2d {

enum class ParamKind { Number, Integer, Boolean, String, Vector2 };

struct ParamSpec {
  std::string name;
  ParamKind kind = ParamKind::Number;
  std::string unit;  // SI, per unit thickness where extensive ("N/m^2 (per m of thickness)")
  std::optional<double> default_number;  // Number/Integer/Boolean(0/1); nullopt = required
  std::optional<std::string> default_string;  // String; for Vector2 "x,y"
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;  // (min, max] instead of [min, max]
  std::string doc;
  std::vector<std::string> choices;  // String: allowed values (empty = any)
  bool optional_no_default = false;  // may be absent, with no default (e.g. cohesion: absent = off)
  std::string absent_means;          // help text of an absent optional key ("mu": wall_mu); empty = "off"
};

// Helpers that keep the tables short and readable.
ParamSpec number(std::string name, std::string unit, std::optional<double> def, double min, double max,
                 std::string doc, bool min_exclusive = false);
ParamSpec positive(std::string name, std::string unit, std::optional<double> def, std::string doc);
ParamSpec integer(std::string name, std::optional<double> def, double min, double max, std::string doc);
ParamSpec boolean(std::string name, bool def, std::string doc);
ParamSpec choice(std::string name, std::string def, std::vector<std::string> choices, std::string doc);
ParamSpec vector2(std::string name, std::string unit, std::optional<Vec2> def, std::string doc);
ParamSpec optional_number(std::string name, std::string unit, double min, double max, std::string doc);

// Parsed and validated values of one engine's parameters.
class ParamValues {
 public:
  double number(const std::string& name) const;
  long long integer(const std::string& name) const;
  bool boolean(const std::string& name) const;
  const std::string& string(const std::string& name) const;
  Vec2 vector2(const std::string& name) const;
  bool given(const std::string& name) const;  // present in the scene file (not defaulted)
  bool has(const std::string& name) const;    // has a value (given or defaulted)

  // Text "key=value, ..." of all values, numbers to 6 digits: the pipeline listing and summaries.
  std::string describe() const;
  // The same with every number exact (shortest round trip): what a state file records to match an
  // engine of a later scene (--from restores an engine's state only for the very same parameters).
  std::string fingerprint() const;

  // Filled by parse_params; public for tests that build engines by hand.
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> strings;
  std::map<std::string, Vec2> vectors;
  std::vector<std::string> given_keys;
  std::vector<std::string> order;

 private:
  std::string text(bool exact_numbers) const;
};

// Validates `table` against `specs`: unknown keys (the message lists the valid ones), wrong types,
// out-of-bound or non-finite values and missing required keys throw InputError(file, prefix+key, why).
// `ignore` names keys handled by the caller (e.g. "type").
ParamValues parse_params(const toml::table& table, const std::vector<ParamSpec>& specs, const std::string& file,
                         const std::string& prefix, const std::vector<std::string>& ignore = {});

// Builds values from defaults plus overrides given as numbers (for tests and the Python module).
ParamValues params_from_map(const std::vector<ParamSpec>& specs, const std::map<std::string, double>& numbers,
                            const std::map<std::string, std::string>& strings = {},
                            const std::string& origin = "<code>");

// One line per parameter: name, unit, default, bounds, doc.
std::string format_param_table(const std::vector<ParamSpec>& specs);

}  // namespace clump2d
