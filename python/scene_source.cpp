#include "scene_source.hpp"

#include <toml++/toml.h>

#include <filesystem>
#include <sstream>
#include <vector>

#include "core/input_error.hpp"

namespace clump2d::py_module {

namespace py = pybind11;

namespace {

const char* const kDictOrigin = "<dict>";

// numpy arrays and scalars become Python lists and numbers first.
py::object plain(py::handle v) {
  if (py::hasattr(v, "tolist") && !py::isinstance<py::str>(v)) return v.attr("tolist")();
  return py::reinterpret_borrow<py::object>(v);
}

bool is_sequence(py::handle v) { return py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v); }

// A scene is a tree a few levels deep (scene.assembly.shape[0].outline); the conversion recurses
// once per level on the C++ stack, so a nesting limit far above any scene keeps a dict nested 1e5
// deep from overflowing the stack, and the containers on the current path catch a cycle (a dict
// holding itself) before it recurses forever.
constexpr std::size_t kMaxNesting = 64;

struct Walk {
  struct Open {
    PyObject* container;
    std::string key;
  };
  std::vector<Open> path;  // the dicts and lists from the scene down to the value being converted

  // Enters container v (at `key`); refuses a cycle and nesting beyond the limit.
  void enter(py::handle v, const std::string& key) {
    for (const Open& o : path)
      if (o.container == v.ptr())
        throw InputError(kDictOrigin, key, "a cycle: this " + std::string(py::isinstance<py::dict>(v) ? "dict" : "list") +
                                               " is the one at " + (o.key.empty() ? std::string("the top of the scene") : "'" + o.key + "'") +
                                               " again (a scene is a tree of dicts and lists, not a graph)");
    if (path.size() >= kMaxNesting)
      throw InputError(kDictOrigin, key, "nested deeper than " + std::to_string(kMaxNesting) +
                                             " dicts and lists (a scene needs a few levels)");
    path.push_back({v.ptr(), key});
  }
  void leave() { path.pop_back(); }
};

// Calls put(value) with the TOML value of v (a table, an array or a scalar); key: the dotted path
// for errors.
template <class Put>
void convert(py::handle raw, const std::string& key, Walk& walk, Put&& put);

toml::table to_table(py::handle d, const std::string& key, Walk& walk) {
  walk.enter(d, key);
  toml::table t;
  for (auto item : py::reinterpret_borrow<py::dict>(d)) {
    if (!py::isinstance<py::str>(item.first))
      throw InputError(kDictOrigin, key, "a key that is not a string: " + std::string(py::str(item.first)));
    const std::string k = item.first.cast<std::string>();
    const std::string path = key.empty() ? k : key + "." + k;
    convert(item.second, path, walk, [&](auto&& value) { t.insert(k, std::forward<decltype(value)>(value)); });
  }
  walk.leave();
  return t;
}

toml::array to_array(py::handle seq, const std::string& key, Walk& walk) {
  walk.enter(seq, key);
  toml::array a;
  std::size_t i = 0;
  for (py::handle item : py::reinterpret_borrow<py::sequence>(seq)) {
    convert(item, key + "[" + std::to_string(i++) + "]", walk,
            [&](auto&& value) { a.push_back(std::forward<decltype(value)>(value)); });
  }
  walk.leave();
  return a;
}

// A TOML integer is 64-bit signed; a larger Python int is named, not cast into a RuntimeError.
std::int64_t to_int64(py::handle v, const std::string& key) {
  int overflow = 0;
  const long long i = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
  if (overflow != 0)
    throw InputError(kDictOrigin, key, "the integer " + std::string(py::str(v)) +
                                           " is outside the 64-bit range of a scene integer (-2**63 .. 2**63 - 1)");
  if (i == -1 && PyErr_Occurred()) throw py::error_already_set();
  return static_cast<std::int64_t>(i);
}

template <class Put>
void convert(py::handle raw, const std::string& key, Walk& walk, Put&& put) {
  const py::object v = plain(raw);
  if (py::isinstance<py::dict>(v)) put(to_table(v, key, walk));
  else if (is_sequence(v)) put(to_array(v, key, walk));
  else if (py::isinstance<py::bool_>(v)) put(v.cast<bool>());
  else if (py::isinstance<py::int_>(v)) put(to_int64(v, key));
  else if (py::isinstance<py::float_>(v)) put(v.cast<double>());
  else if (py::isinstance<py::str>(v)) put(v.cast<std::string>());
  else if (v.is_none()) throw InputError(kDictOrigin, key, "None is not a scene value (leave the key out for its default)");
  else throw InputError(kDictOrigin, key, "a " + std::string(py::str(v.get_type().attr("__name__"))) + " is not a scene value (numbers, strings, booleans, lists and dicts are)");
}

}  // namespace

std::string scene_toml(py::handle scene) {
  if (!py::isinstance<py::dict>(scene)) throw InputError(kDictOrigin, "", "a scene dict must be a dict");
  Walk walk;
  std::ostringstream o;
  o << to_table(scene, "", walk) << "\n";
  return o.str();
}

toml::table scene_table(py::handle dict, const std::string& origin, const std::string& key_prefix) {
  Walk walk;
  try {
    return to_table(dict, "", walk);
  } catch (const InputError& e) {
    throw InputError(origin, key_prefix + e.key(), e.reason());
  }
}

LoadedScene load_scene_source(py::handle source, const std::string& base_dir) {
  const std::filesystem::path base = base_dir.empty() ? std::filesystem::current_path() : std::filesystem::path(base_dir);
  if (py::isinstance<py::dict>(source)) return read_scene_text(scene_toml(source), kDictOrigin, base);
  const py::object pathlike = py::module_::import("os").attr("PathLike");
  if (py::isinstance(source, pathlike)) return read_scene_file(py::str(py::module_::import("os").attr("fspath")(source)).cast<std::string>());
  if (py::isinstance<py::str>(source)) {
    const std::string s = source.cast<std::string>();
    if (s.find('\n') != std::string::npos || s.find('=') != std::string::npos)
      return read_scene_text(s, "<TOML string>", base);
    return read_scene_file(s);
  }
  throw InputError("", "", "a scene is a path, a TOML string or a dict, not a " +
                               std::string(py::str(source.get_type().attr("__name__"))));
}

}  // namespace clump2d::py_module
