// An engine parameter changed between steps (docs/python.md, Control): read with the scene
// reader's rules, the engines rebuilt as `clump2d run --resume` rebuilds them, in memory.
#include <pybind11/stl.h>

#include <toml++/toml.h>

#include "core/input_error.hpp"
#include "core/state_io.hpp"
#include "run/engine_registry.hpp"
#include "run/runner.hpp"
#include "scene_lock.hpp"
#include "scene_source.hpp"
#include "simulation.hpp"

namespace clump2d::py_module {

namespace py = pybind11;

namespace {

// The engine `engine` names: its index in the list, or its type.
std::size_t engine_index(const Scene& s, py::handle engine) {
  if (py::isinstance<py::str>(engine)) {
    const std::string type = engine.cast<std::string>();
    for (std::size_t i = 0; i < s.engines.size(); ++i)
      if (type == s.engines[i]->type()) return i;
    throw py::key_error("Simulation.set_param: the scene lists no engine '" + type + "'");
  }
  const long long i = py::cast<long long>(engine);
  if (i < 0 || i >= static_cast<long long>(s.engines.size()))
    throw py::index_error("Simulation.set_param: engine index " + std::to_string(i) + " out of range: the scene lists " +
                          std::to_string(s.engines.size()) + " engines");
  return static_cast<std::size_t>(i);
}

// The parameters the scene gave (not the defaults), as the dict values of a scene.
py::dict given_params(const ParamValues& old, const std::vector<ParamSpec>& specs) {
  py::dict given;
  for (const std::string& k : old.given_keys) {
    const ParamSpec* spec = nullptr;
    for (const ParamSpec& p : specs)
      if (p.name == k) spec = &p;
    if (old.numbers.count(k)) {
      const double v = old.numbers.at(k);
      if (spec && spec->kind == ParamKind::Integer) given[py::str(k)] = static_cast<long long>(v);
      else if (spec && spec->kind == ParamKind::Boolean) given[py::str(k)] = v != 0.0;
      else given[py::str(k)] = v;
    } else if (old.strings.count(k)) {
      given[py::str(k)] = old.strings.at(k);
    } else if (old.vectors.count(k)) {
      given[py::str(k)] = py::make_tuple(old.vectors.at(k).x, old.vectors.at(k).y);
    }
  }
  return given;
}

}  // namespace

py::list Simulation::engine_list() {
  const SceneLock hold(lock_);
  py::list out;
  const py::list listed = state()["engines"];
  for (std::size_t i = 0; i < listed.size(); ++i) {
    py::dict d = listed[i];
    d["index"] = i;
    out.append(d);
  }
  return out;
}

void Simulation::resetup_engines() {
  // The stiffness hints are maxima over the listed laws (contact_law.hpp): from zero again, so a
  // lowered kn lowers the critical timestep and the guards' floors too.
  loaded_.scene.stiffness = StiffnessHint{};
  setup_engines(loaded_.scene, false);
}

void Simulation::set_param(py::handle engine, const std::string& key, py::handle value) {
  const SceneLock hold(lock_);
  refuse_edit("set_param", true);
  Scene& s = loaded_.scene;
  const std::size_t index = engine_index(s, engine);
  const EngineInfo* info = find_engine(s.engines[index]->type());
  const std::vector<ParamSpec> specs = info->params();
  // The keys the scene gave, with this one replaced, read as the reader reads an [[engine]] table:
  // the same unknown-key, type, bound and cross-key rules, and an InputError naming engine and key.
  py::dict given = given_params(s.engines[index]->params(), specs);
  given[py::str(key)] = value;
  const std::string origin = "Simulation.set_param";
  const std::string prefix = "engine[" + std::to_string(index) + "]." + info->name + ".";
  const toml::table table = scene_table(given, origin, prefix);
  ParamValues changed = parse_params(table, specs, origin, prefix);
  setup();
  book_user_work();
  // As `clump2d run --resume` does with a checkpoint, in memory: every engine saves its state, is
  // built again from its parameters (this one from the new ones) and gets its state back, then all
  // are set up. An engine whose setup refuses the new value (a timestep above the stability limit)
  // leaves the engines as they were: the old ones are built and set up again the same way.
  std::vector<std::string> saved, types;
  std::vector<ParamValues> params;
  for (const auto& e : s.engines) {
    StateWriter w;
    e->save_state(w);
    saved.push_back(w.buffer());
    types.emplace_back(e->type());
    params.push_back(e->params());
  }
  auto rebuild = [&](std::size_t at, const ParamValues& with) {
    std::vector<std::unique_ptr<Engine>> fresh;
    for (std::size_t i = 0; i < types.size(); ++i) {
      std::unique_ptr<Engine> e;
      try {
        e = find_engine(types[i])->create(i == at ? with : params[i]);
      } catch (const InputError&) {
        throw;
      } catch (const std::exception& err) {
        throw InputError(origin, prefix + key, err.what());
      }
      StateReader r(saved[i], origin);
      e->load_state(r);
      fresh.push_back(std::move(e));
    }
    return fresh;
  };
  std::vector<std::unique_ptr<Engine>> fresh = rebuild(index, changed);  // a constructor's refusal changes nothing
  s.engines = std::move(fresh);
  try {
    resetup_engines();
  } catch (const std::exception& e) {
    s.engines = rebuild(types.size(), ParamValues{});
    resetup_engines();
    // Named by the parameter that made the setup refuse (as a scene file's key would be).
    const auto* input = dynamic_cast<const InputError*>(&e);
    throw InputError(origin, prefix + key, std::string("the engines' setup refuses the new value: ") +
                                               (input ? input->key() + ": " + input->reason() : std::string(e.what())) +
                                               "; the engines are as they were");
  }
  loaded_.pipeline.at(index) = std::string(info->name) + "(" + s.engines[index]->params().describe() + ")";
  mark_edited();  // a stiffness changes the energy stored in the springs now
  remember_kinetic();
}

}  // namespace clump2d::py_module
