#include "cli/export_command.hpp"

#include "cli/cli_errors.hpp"

#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/engine.hpp"
#include "core/grain_fields.hpp"
#include "protocols/protocol.hpp"
#include "core/input_error.hpp"
#include "core/output_target.hpp"
#include "core/state_io.hpp"
#include "run/runner.hpp"
#include "run/scene_reader.hpp"

namespace clump2d {

namespace {

struct ExportArgs {
  std::string scene;
  std::string from;
  std::string out = "-";
  bool no_setup = false;
};

nlohmann::ordered_json engine_json(const Engine& e) {
  nlohmann::ordered_json j;
  j["type"] = e.type();
  nlohmann::ordered_json p = nlohmann::ordered_json::object();
  const ParamValues& v = e.params();
  for (const auto& [k, x] : v.numbers) p[k] = x;
  for (const auto& [k, s] : v.strings) p[k] = s;
  for (const auto& [k, x] : v.vectors) p[k] = {x.x, x.y};
  j["params"] = p;
  j["given"] = v.given_keys;
  return j;
}

nlohmann::ordered_json scene_json(const LoadedScene& loaded) {
  const Scene& s = loaded.scene;
  nlohmann::ordered_json j;
  j["format"] = "clump2d-export-1";
  j["scene_file"] = s.scene_file;
  j["case_sha256"] = s.scene_hash;
  j["name"] = loaded.settings.name;
  j["seed"] = s.seed;
  j["units"] = "SI per unit thickness (mass kg/m, inertia kg m, force N/m, stiffness N/m^2)";
  j["thickness"] = s.thickness;
  j["density"] = s.density;
  j["dt"] = s.dt;
  j["step"] = s.step;
  j["time"] = s.time;
  j["steps"] = s.max_steps;
  j["output_interval"] = loaded.settings.output_interval;
  j["cell"] = {{"periodic", s.cell.periodic},
               {"h", {{s.cell.h.xx, s.cell.h.xy}, {s.cell.h.yx, s.cell.h.yy}}},
               {"velocity_gradient",
                {{s.cell.velocity_gradient.xx, s.cell.velocity_gradient.xy},
                 {s.cell.velocity_gradient.yx, s.cell.velocity_gradient.yy}}}};
  const Vec2 reference = strain_reference(s);
  j["strain_reference"] = {reference.x, reference.y};
  nlohmann::ordered_json walls = nlohmann::ordered_json::array();
  for (const Wall& w : s.walls)
    walls.push_back({{"name", w.name},
                     {"point", {w.point.x, w.point.y}},
                     {"normal", {w.normal.x, w.normal.y}},
                     {"velocity", {w.velocity.x, w.velocity.y}}});
  j["walls"] = walls;
  const GrainArrays& g = s.grains;
  const ElementArrays& el = s.elements;
  nlohmann::ordered_json grains = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < g.size(); ++i) {
    nlohmann::ordered_json e = nlohmann::ordered_json::array();
    for (int k = g.first_element[i]; k < g.first_element[i] + g.element_count[i]; ++k)
      e.push_back({el.wx[k], el.wy[k], el.radius[k], el.ox[k], el.oy[k]});
    nlohmann::ordered_json grain;
    for (const GrainField& f : grain_fields())  // the exported fields (core/grain_fields.hpp), then the elements
      if (f.outputs & kGrainExport) visit_field(f, g, [&](const auto& v) { grain[f.name] = v[i]; });
    grain["elements"] = e;
    grains.push_back(grain);
  }
  j["grain_element_columns"] = {"wx", "wy", "r", "ox", "oy"};
  j["grains"] = grains;
  nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
  const std::size_t stride = s.history_layout.stride();
  const bool rows = s.pair_history.size() == s.pairs.size() * stride;  // none yet in a scene never set up: zeros
  for_each_pair_index_in_order(s.pairs, first_pair_run_end(s.pairs), [&](std::size_t i) {
    const ElementPair& p = s.pairs[i];
    if (!p.touching) return;
    nlohmann::ordered_json row = {p.a, p.b, p.image_x, p.image_y, p.normal_force, p.shear_force};
    for (std::size_t k = 0; k < stride; ++k) row.push_back(rows ? s.pair_history[i * stride + k] : 0.0);
    pairs.push_back(row);
  });
  // The laws' history values by their names ("<law>.<name>", the scene's history layout).
  nlohmann::ordered_json columns = {"a", "b", "image_x", "image_y", "normal_force", "shear_force"};
  for (const HistorySlot& slot : s.history_layout.slots) columns.push_back(slot.name);
  j["pair_columns"] = columns;
  j["touching_pairs"] = pairs;
  // Element-wall contacts carry a tangential history too: a route that cannot hand it over must
  // see it to refuse it.
  nlohmann::ordered_json wall_pairs = nlohmann::ordered_json::array();
  const bool wall_rows = s.wall_pair_history.size() == s.wall_pairs.size() * stride;
  for (std::size_t w = 0; w < s.wall_pairs.size(); ++w) {
    const WallPair& p = s.wall_pairs[w];
    if (!p.touching) continue;
    nlohmann::ordered_json row = {p.element, p.wall, p.normal_force, p.shear_force};
    for (std::size_t k = 0; k < stride; ++k) row.push_back(wall_rows ? s.wall_pair_history[w * stride + k] : 0.0);
    wall_pairs.push_back(row);
  }
  nlohmann::ordered_json wall_columns = {"element", "wall", "normal_force", "shear_force"};
  for (const HistorySlot& slot : s.history_layout.slots) wall_columns.push_back(slot.name);
  j["wall_pair_columns"] = wall_columns;
  j["touching_wall_pairs"] = wall_pairs;
  nlohmann::ordered_json engines = nlohmann::ordered_json::array();
  for (const auto& e : s.engines) engines.push_back(engine_json(*e));
  j["engines"] = engines;
  j["pipeline"] = loaded.pipeline;
  return j;
}

}  // namespace

void register_export_command(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* ex = app.add_subcommand(
      "export", "write the scene as built (grains, exact masses/inertias, elements, cell, walls, engines) as JSON");
  ex->add_option("scene", args->scene, "scene file (TOML)")->required();
  ex->add_option("--from", args->from, "start from a saved state (as `run --from`)");
  ex->add_option("--out", args->out, "output JSON file (- = standard output)");
  ex->add_flag("--no-setup", args->no_setup, "do not set up the engines (dt stays as the scene gives it)");
  ex->callback([args] {
    guarded([&] {
      if (args->out != "-") check_output_target(args->out, "", "--out");
      LoadedScene loaded = read_scene_file(args->scene);
      // As `run --from` (engines of the same type and parameters restored): the exported dt is the
      // one the native run from this state uses, not a recomputation on the loaded contacts.
      if (!args->from.empty()) load_state_file(loaded.scene, args->from, StateUse::continue_run);
      if (!args->no_setup) setup_engines(loaded.scene);
      const std::string text = scene_json(loaded).dump(1) + "\n";
      if (args->out == "-") {
        std::cout << text;
      } else {
        write_file_atomic(args->out, text);
      }
    });
  });
}

}  // namespace clump2d
