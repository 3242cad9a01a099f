#include "scene_source.hpp"

#include <toml++/toml.h>

#include <filesystem>
#include <sstream>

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

// Calls put(value) with the TOML value of v (a table, an array or a scalar); key: the dotted path
// for errors.
template <class Put>
void convert(py::handle raw, const std::string& key, Put&& put);

toml::table to_table(py::handle d, const std::string& key) {
  toml::table t;
  for (auto item : py::reinterpret_borrow<py::dict>(d)) {
    if (!py::isinstance<py::str>(item.first))
      throw InputError(kDictOrigin, key, "a key that is not a string: " + std::string(py::str(item.first)));
    const std::string k = item.first.cast<std::string>();
    const std::string path = key.empty() ? k : key + "." + k;
    convert(item.second, path, [&](auto&& value) { t.insert(k, std::forward<decltype(value)>(value)); });
  }
  return t;
}

toml::array to_array(py::handle seq, const std::string& key) {
  toml::array a;
  std::size_t i = 0;
  for (py::handle item : py::reinterpret_borrow<py::sequence>(seq)) {
    convert(item, key + "[" + std::to_string(i++) + "]", [&](auto&& value) { a.push_back(std::forward<decltype(value)>(value)); });
  }
  return a;
}

template <class Put>
void convert(py::handle raw, const std::string& key, Put&& put) {
  const py::object v = plain(raw);
  if (py::isinstance<py::dict>(v)) put(to_table(v, key));
  else if (is_sequence(v)) put(to_array(v, key));
  else if (py::isinstance<py::bool_>(v)) put(v.cast<bool>());
  else if (py::isinstance<py::int_>(v)) put(v.cast<std::int64_t>());
  else if (py::isinstance<py::float_>(v)) put(v.cast<double>());
  else if (py::isinstance<py::str>(v)) put(v.cast<std::string>());
  else if (v.is_none()) throw InputError(kDictOrigin, key, "None is not a scene value (leave the key out for its default)");
  else throw InputError(kDictOrigin, key, "a " + std::string(py::str(v.get_type().attr("__name__"))) + " is not a scene value (numbers, strings, booleans, lists and dicts are)");
}

}  // namespace

std::string scene_toml(py::handle scene) {
  if (!py::isinstance<py::dict>(scene)) throw InputError(kDictOrigin, "", "a scene dict must be a dict");
  std::ostringstream o;
  o << to_table(scene, "") << "\n";
  return o.str();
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
