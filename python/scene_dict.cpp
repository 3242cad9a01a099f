#include "scene_dict.hpp"

#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "core/engine.hpp"
#include "core/grain_fields.hpp"
#include "protocols/protocol.hpp"
#include "module_arrays.hpp"

namespace clump2d::py_module {

namespace {

py::dict engine_params(const Engine& e) {
  py::dict d;
  const ParamValues& p = e.params();
  for (const auto& [k, v] : p.numbers) d[py::str(k)] = v;
  for (const auto& [k, v] : p.strings) d[py::str(k)] = v;
  for (const auto& [k, v] : p.vectors) d[py::str(k)] = py::make_tuple(v.x, v.y);
  py::list given;
  for (const auto& k : p.given_keys) given.append(k);
  d["_given"] = given;
  return d;
}

}  // namespace

// Everything YADE needs to build the same scene (see read_scene's docstring).
py::dict scene_dict(const LoadedScene& ls) {
  const Scene& s = ls.scene;
  py::dict out;
  out["name"] = ls.settings.name;
  out["scene_file"] = s.scene_file;
  out["case_sha256"] = s.scene_hash;  // the key summary.json and `clump2d export` use
  out["seed"] = s.seed;
  out["thickness"] = s.thickness;
  out["density"] = s.density;
  out["dt"] = s.dt;
  out["time"] = s.time;
  out["step"] = s.step;
  out["steps"] = s.max_steps;
  out["output_interval"] = ls.settings.output_interval;
  out["stage"] = std::string(current_stage(s).name);

  const auto& el = s.elements;
  py::dict e;
  e["x"] = to_array(el.wx);
  e["y"] = to_array(el.wy);
  e["r"] = to_array(el.radius);
  e["grain"] = to_array(el.grain);
  e["ox"] = to_array(el.ox);
  e["oy"] = to_array(el.oy);
  out["elements"] = e;

  const auto& gr = s.grains;
  py::dict g;
  for (const GrainField& f : grain_fields())  // core/grain_fields.hpp
    if (f.outputs & kGrainSceneDict) visit_field(f, gr, [&](const auto& v) { g[f.name] = to_array(v); });
  out["grains"] = g;

  py::dict c;
  c["periodic"] = s.cell.periodic;
  c["h"] = mat2(s.cell.h);
  c["h_initial"] = mat2(s.cell.h_initial);
  c["velocity_gradient"] = mat2(s.cell.velocity_gradient);
  out["cell"] = c;

  // Element-pair contact histories (the collider's list), so another code can start from the same
  // tangential forces: "history" holds every listed law's values by their full names
  // ("<law>.<name>", Scene::history_layout); shear_x, shear_y, normal_x, normal_y repeat the slots of
  // those short names (yade_cundall_strack: the shear-force vector on b, N/m, and the normal of the
  // last evaluation), zero when no listed law keeps them.
  {
    const std::size_t n = s.pairs.size(), stride = s.history_layout.stride();
    const bool rows = s.pair_history.size() == n * stride;  // a hand-built list has none yet: zeros
    std::vector<int> a(n), b(n), ix(n), iy(n), touching(n);
    std::vector<double> fn(n), fs(n);
    for (std::size_t i = 0; i < n; ++i) {
      const ElementPair& p = s.pairs[i];
      a[i] = p.a;
      b[i] = p.b;
      ix[i] = p.image_x;
      iy[i] = p.image_y;
      touching[i] = static_cast<int>(p.touching);
      fn[i] = p.normal_force;
      fs[i] = p.shear_force;
    }
    py::dict pd, hist;
    pd["a"] = to_array(a);
    pd["b"] = to_array(b);
    pd["image_x"] = to_array(ix);
    pd["image_y"] = to_array(iy);
    pd["touching"] = to_array(touching);
    pd["normal_force"] = to_array(fn);
    pd["shear_force"] = to_array(fs);
    for (const char* short_name : {"shear_x", "shear_y", "normal_x", "normal_y"}) pd[short_name] = to_array(std::vector<double>(n, 0.0));
    for (std::size_t k = 0; k < stride; ++k) {
      std::vector<double> col(n);
      for (std::size_t i = 0; i < n; ++i) col[i] = rows ? s.pair_history[i * stride + k] : 0.0;
      const std::string& name = s.history_layout.slots[k].name;
      hist[py::str(name)] = to_array(col);
      const std::string short_name = name.substr(name.find('.') + 1);
      if (short_name == "shear_x" || short_name == "shear_y" || short_name == "normal_x" || short_name == "normal_y")
        pd[py::str(short_name)] = to_array(col);
    }
    pd["history"] = hist;
    out["pairs"] = pd;
  }

  py::list walls;
  for (const Wall& w : s.walls) {
    py::dict d;
    d["name"] = w.name;
    d["point"] = py::make_tuple(w.point.x, w.point.y);
    d["normal"] = py::make_tuple(w.normal.x, w.normal.y);
    d["velocity"] = py::make_tuple(w.velocity.x, w.velocity.y);
    walls.append(d);
  }
  out["walls"] = walls;

  py::list engines;
  for (const auto& eng : s.engines) {
    py::dict d;
    d["type"] = eng->type();
    d["params"] = engine_params(*eng);
    engines.append(d);
  }
  out["engines"] = engines;
  out["pipeline"] = ls.pipeline;
  out["grain_type_names"] = s.grain_type_names;
  return out;
}

py::dict engine_summaries(const Scene& s) {
  py::dict out;
  py::object loads = py::module_::import("json").attr("loads");
  for (const Protocol* protocol : protocols_of(s)) {
    const std::string j = protocol->summary_json();
    if (j.empty()) continue;
    const py::dict d = loads(j);
    for (auto item : d) out[item.first] = item.second;
  }
  return out;
}

}  // namespace clump2d::py_module
