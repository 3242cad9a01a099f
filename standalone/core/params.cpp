#include "core/params.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <toml++/toml.h>

#include "core/input_error.hpp"

namespace clump2d {

ParamSpec number(std::string name, std::string unit, std::optional<double> def, double min, double max,
                 std::string doc, bool min_exclusive) {
  ParamSpec s;
  s.name = std::move(name);
  s.kind = ParamKind::Number;
  s.unit = std::move(unit);
  s.default_number = def;
  s.min = min;
  s.max = max;
  s.min_exclusive = min_exclusive;
  s.doc = std::move(doc);
  return s;
}

ParamSpec positive(std::string name, std::string unit, std::optional<double> def, std::string doc) {
  return number(std::move(name), std::move(unit), def, 0.0, std::numeric_limits<double>::infinity(),
                std::move(doc), true);
}

ParamSpec integer(std::string name, std::optional<double> def, double min, double max, std::string doc) {
  ParamSpec s = number(std::move(name), "-", def, min, max, std::move(doc));
  s.kind = ParamKind::Integer;
  return s;
}

ParamSpec boolean(std::string name, bool def, std::string doc) {
  ParamSpec s = number(std::move(name), "-", def ? 1.0 : 0.0, 0, 1, std::move(doc));
  s.kind = ParamKind::Boolean;
  return s;
}

ParamSpec choice(std::string name, std::string def, std::vector<std::string> choices, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.kind = ParamKind::String;
  s.unit = std::string(1, '-');  // (GCC 12 -Wrestrict false positive on = "-")
  s.default_string = std::move(def);  // every string key has a default ("" allowed)
  s.choices = std::move(choices);
  s.doc = std::move(doc);
  return s;
}

ParamSpec vector2(std::string name, std::string unit, std::optional<Vec2> def, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.kind = ParamKind::Vector2;
  s.unit = std::move(unit);
  if (def) s.default_string = std::to_string(def->x) + "," + std::to_string(def->y);
  s.doc = std::move(doc);
  return s;
}

ParamSpec optional_number(std::string name, std::string unit, double min, double max, std::string doc) {
  ParamSpec s = number(std::move(name), std::move(unit), std::nullopt, min, max, std::move(doc));
  s.optional_no_default = true;
  return s;
}

namespace {

std::string kind_name(ParamKind k) {
  switch (k) {
    case ParamKind::Number: return "number";
    case ParamKind::Integer: return "integer";
    case ParamKind::Boolean: return "boolean";
    case ParamKind::String: return "string";
    case ParamKind::Vector2: return "array of 2 numbers";
  }
  return "?";
}

std::string bounds_text(const ParamSpec& s) {
  std::ostringstream o;
  const bool lo = std::isfinite(s.min), hi = std::isfinite(s.max);
  if (!lo && !hi) return "any finite value";
  if (lo && hi) o << (s.min_exclusive ? "(" : "[") << s.min << ", " << s.max << "]";
  else if (lo) o << (s.min_exclusive ? "> " : ">= ") << s.min;
  else o << "<= " << s.max;
  return o.str();
}

void check_bounds(const ParamSpec& s, double v, const std::string& file, const std::string& key) {
  if (!std::isfinite(v)) throw InputError(file, key, "value is not finite");
  const bool below = s.min_exclusive ? v <= s.min : v < s.min;
  if (below || v > s.max) {
    std::ostringstream o;
    o << "value " << v << " out of bounds: must be " << bounds_text(s);
    throw InputError(file, key, o.str());
  }
}

std::optional<double> as_number(const toml::node& n) {
  if (auto v = n.value_exact<double>()) return *v;
  if (auto v = n.value_exact<int64_t>()) return static_cast<double>(*v);
  return std::nullopt;
}

void fill_default(ParamValues& out, const ParamSpec& s) {
  if (s.kind == ParamKind::String) {
    if (s.default_string) out.strings[s.name] = *s.default_string;
  } else if (s.kind == ParamKind::Vector2) {
    if (s.default_string) {
      const auto comma = s.default_string->find(',');
      out.vectors[s.name] = {std::stod(s.default_string->substr(0, comma)),
                             std::stod(s.default_string->substr(comma + 1))};
    }
  } else if (s.default_number) {
    out.numbers[s.name] = *s.default_number;
  }
}

bool has_default(const ParamSpec& s) {
  return s.default_number.has_value() || s.default_string.has_value() || s.optional_no_default;
}

}  // namespace

ParamValues parse_params(const toml::table& table, const std::vector<ParamSpec>& specs, const std::string& file,
                         const std::string& prefix, const std::vector<std::string>& ignore) {
  ParamValues out;
  for (const auto& [key_node, value] : table) {
    const std::string key(key_node.str());
    bool skip = false;
    for (const auto& i : ignore) skip = skip || i == key;
    if (skip) continue;
    const ParamSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == key) spec = &s;
    const std::string full = prefix + key;
    if (!spec) {
      std::string valid;
      for (const auto& s : specs) valid += (valid.empty() ? "" : ", ") + s.name;
      throw InputError(file, full, "unknown key; valid keys: " + (valid.empty() ? std::string("(none)") : valid));
    }
    switch (spec->kind) {
      case ParamKind::Number: {
        auto v = as_number(value);
        if (!v) throw InputError(file, full, "expected a number, got " + std::string(toml::impl::node_type_friendly_names[static_cast<int>(value.type())]));
        check_bounds(*spec, *v, file, full);
        out.numbers[key] = *v;
        break;
      }
      case ParamKind::Integer: {
        auto v = value.value_exact<int64_t>();
        if (!v) throw InputError(file, full, "expected an integer");
        check_bounds(*spec, static_cast<double>(*v), file, full);
        out.numbers[key] = static_cast<double>(*v);
        break;
      }
      case ParamKind::Boolean: {
        auto v = value.value_exact<bool>();
        if (!v) throw InputError(file, full, "expected true or false");
        out.numbers[key] = *v ? 1.0 : 0.0;
        break;
      }
      case ParamKind::String: {
        auto v = value.value_exact<std::string>();
        if (!v) throw InputError(file, full, "expected a string");
        if (!spec->choices.empty()) {
          bool ok = false;
          std::string list;
          for (const auto& c : spec->choices) {
            ok = ok || c == *v;
            list += (list.empty() ? "" : ", ") + c;
          }
          if (!ok) throw InputError(file, full, "'" + *v + "' is not one of: " + list);
        }
        out.strings[key] = *v;
        break;
      }
      case ParamKind::Vector2: {
        const auto* arr = value.as_array();
        if (!arr || arr->size() != 2) throw InputError(file, full, "expected an array of 2 numbers");
        auto x = as_number(*arr->get(0)), y = as_number(*arr->get(1));
        if (!x || !y) throw InputError(file, full, "expected an array of 2 numbers");
        if (!std::isfinite(*x) || !std::isfinite(*y)) throw InputError(file, full, "value is not finite");
        out.vectors[key] = {*x, *y};
        break;
      }
    }
    out.given_keys.push_back(key);
  }
  for (const auto& s : specs) {
    out.order.push_back(s.name);
    if (out.given(s.name)) continue;
    if (!has_default(s)) throw InputError(file, prefix + s.name, "required key is missing (" + s.doc + ")");
    fill_default(out, s);
  }
  return out;
}

ParamValues params_from_map(const std::vector<ParamSpec>& specs, const std::map<std::string, double>& numbers,
                            const std::map<std::string, std::string>& strings, const std::string& origin) {
  toml::table t;
  for (const auto& [k, v] : numbers) {
    const ParamSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == k) spec = &s;
    if (spec && spec->kind == ParamKind::Integer) t.insert(k, static_cast<int64_t>(v));
    else if (spec && spec->kind == ParamKind::Boolean) t.insert(k, v != 0.0);
    else t.insert(k, v);
  }
  for (const auto& [k, v] : strings) t.insert(k, v);
  return parse_params(t, specs, origin, "");
}

double ParamValues::number(const std::string& name) const {
  auto it = numbers.find(name);
  if (it == numbers.end()) throw std::logic_error("parameter '" + name + "' has no numeric value");
  return it->second;
}
long long ParamValues::integer(const std::string& name) const { return static_cast<long long>(number(name)); }
bool ParamValues::boolean(const std::string& name) const { return number(name) != 0.0; }
const std::string& ParamValues::string(const std::string& name) const {
  auto it = strings.find(name);
  if (it == strings.end()) throw std::logic_error("parameter '" + name + "' has no string value");
  return it->second;
}
Vec2 ParamValues::vector2(const std::string& name) const {
  auto it = vectors.find(name);
  if (it == vectors.end()) throw std::logic_error("parameter '" + name + "' has no vector value");
  return it->second;
}
bool ParamValues::given(const std::string& name) const {
  for (const auto& k : given_keys)
    if (k == name) return true;
  return false;
}
bool ParamValues::has(const std::string& name) const {
  return numbers.count(name) || strings.count(name) || vectors.count(name);
}

namespace {
// The shortest text that reads back as the same double: fingerprint() is what a state file records
// to tell whether an engine of a later scene has the same parameters, so it must not round
// (at 6 digits a safety factor moved by 1e-9 read as unchanged, and --from restored the old dt).
std::string exact(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
}  // namespace

std::string ParamValues::describe() const { return text(false); }

std::string ParamValues::fingerprint() const { return text(true); }

std::string ParamValues::text(bool exact_numbers) const {
  std::ostringstream o;
  o.precision(6);
  auto num = [&](double v) {
    if (exact_numbers) o << exact(v);
    else o << v;
  };
  bool first = true;
  for (const auto& k : order) {
    if (!has(k)) continue;
    o << (first ? "" : ", ") << k << "=";
    first = false;
    if (auto n = numbers.find(k); n != numbers.end()) num(n->second);
    else if (auto s = strings.find(k); s != strings.end()) o << '"' << s->second << '"';
    else if (auto v = vectors.find(k); v != vectors.end()) {
      o << "[";
      num(v->second.x);
      o << ", ";
      num(v->second.y);
      o << "]";
    }
  }
  return o.str();
}

std::string format_param_table(const std::vector<ParamSpec>& specs) {
  std::ostringstream o;
  for (const auto& s : specs) {
    o << "  " << s.name << " (" << kind_name(s.kind) << ", " << s.unit << ")";
    if (s.default_number && s.kind == ParamKind::Boolean) o << "  default " << (*s.default_number ? "true" : "false");
    else if (s.default_number) o << "  default " << *s.default_number;
    else if (s.default_string) o << "  default " << *s.default_string;
    else if (s.optional_no_default) o << "  optional (absent = " << (s.absent_means.empty() ? "off" : s.absent_means) << ")";
    else o << "  REQUIRED";
    if (s.kind == ParamKind::Number || s.kind == ParamKind::Integer) o << "  bounds " << bounds_text(s);
    if (!s.choices.empty()) {
      o << "  one of:";
      for (const auto& c : s.choices) o << " " << c;
    }
    o << "\n      " << s.doc << "\n";
  }
  return o.str();
}

}  // namespace clump2d
