#include "run/series_columns.hpp"

#include <array>
#include <cstdio>

namespace clump2d {

namespace {

using K = SeriesColumn::Kind;
using V = const SeriesRowValues&;

// clang-format off
const std::array<SeriesColumn, 29> kColumns{{
    {"step", "-", K::integer, 0, nullptr, [](V v) { return v.step; }, nullptr, true},
    {"time", "s", K::real, 10, [](V v) { return v.time; }},
    {"stage", "name of the protocol stage", K::text, 0, nullptr, nullptr, [](V v) -> const std::string& { return v.stage; }},
    {"eps_xx", "- (logarithmic, compression positive, from the reference size)", K::real, 10, [](V v) { return v.o.eps_xx; }, nullptr, nullptr, true},
    {"eps_yy", "-", K::real, 10, [](V v) { return v.o.eps_yy; }},
    {"eps_a", "- (axial = y, compression positive)", K::real, 10, [](V v) { return v.o.eps_a; }, nullptr, nullptr, true},
    {"eps_v", "- ((A - A_ref)/A_ref, dilation positive)", K::real, 10, [](V v) { return v.o.eps_v; }},
    {"sxx", "Pa (Love-Weber, grain-centroid branch vectors, compression positive)", K::real, 10, [](V v) { return v.o.sxx; }, nullptr, nullptr, true},
    {"syy", "Pa", K::real, 10, [](V v) { return v.o.syy; }},
    {"sxy", "Pa", K::real, 10, [](V v) { return v.o.sxy; }},
    {"p", "Pa ((s1+s3)/2)", K::real, 10, [](V v) { return v.o.p; }, nullptr, nullptr, true},
    {"q", "Pa ((s1-s3)/2)", K::real, 10, [](V v) { return v.o.q; }},
    {"sin_phi", "- (q/p)", K::real, 10, [](V v) { return v.o.sin_phi; }},
    {"sxx_wall", "Pa (mean wall force of the left/right pair / length, wall box only)", K::real, 10, [](V v) { return v.o.sxx_wall; }, nullptr, nullptr, true},
    {"syy_wall", "Pa (bottom/top)", K::real, 10, [](V v) { return v.o.syy_wall; }},
    {"coordination", "- (grain-grain contacts per grain)", K::real, 6, [](V v) { return v.o.coordination; }, nullptr, nullptr, true},
    {"unbalanced", "- (mean net force / mean contact force)", K::real, 6, [](V v) { return v.o.unbalanced; }},
    {"kinetic", "J/m (per unit thickness; fluctuation)", K::real, 10, [](V v) { return v.o.kinetic; }, nullptr, nullptr, true},
    {"solid_fraction", "-", K::real, 8, [](V v) { return v.o.solid_fraction; }},
    {"elastic", "J/m", K::real, 10, [](V v) { return v.elastic; }},
    {"boundary_work", "J/m (cumulative)", K::real, 10, [](V v) { return v.energy.boundary_work; }, nullptr, nullptr, true},
    {"gravity_work", "J/m", K::real, 10, [](V v) { return v.energy.gravity_work; }},
    {"friction_dissipation", "J/m", K::real, 10, [](V v) { return v.energy.friction_dissipation; }},
    {"viscous_dissipation", "J/m", K::real, 10, [](V v) { return v.energy.viscous_dissipation; }, nullptr, nullptr, true},
    {"local_damping_dissipation", "J/m", K::real, 10, [](V v) { return v.energy.local_damping_dissipation; }},
    {"dashpot_dissipation", "J/m", K::real, 10, [](V v) { return v.energy.dashpot_dissipation; }},
    {"energy_error", "- ((initial + work in - stored - dissipated) / max(initial + work in, stored + dissipated))",
     K::real, 6, [](V v) { return v.energy_error; }, nullptr, nullptr, true},
    {"dt", "s", K::real, 6, [](V v) { return v.dt; }, nullptr, nullptr, true},
    {"max_overlap_ratio", "- (largest overlap / smaller radius this step)", K::real, 6, [](V v) { return v.max_overlap_ratio; }},
}};
// clang-format on

std::string make_header() {
  std::string h;
  for (const SeriesColumn& c : kColumns) {
    if (!h.empty()) h += ',';
    h += c.name;
  }
  return h;
}

std::string make_units_json() {
  std::string j = "{";
  bool first = true;
  for (const SeriesColumn& c : kColumns) {
    if (!first) j += c.new_line ? "," : ", ";
    if (c.new_line) j += "\n  ";
    j += std::string("\"") + c.name + "\": \"" + c.unit + "\"";
    first = false;
  }
  return j + "\n}";
}

}  // namespace

std::span<const SeriesColumn> series_columns() { return kColumns; }

const std::string& series_header() {
  static const std::string header = make_header();
  return header;
}

const std::string& series_units_json() {
  static const std::string units = make_units_json();
  return units;
}

std::string format_series_row(const SeriesRowValues& v) {
  std::string row;
  char buf[64];
  for (const SeriesColumn& c : kColumns) {
    if (&c != kColumns.data()) row += ',';
    switch (c.kind) {
      case SeriesColumn::Kind::integer:
        std::snprintf(buf, sizeof buf, "%lld", c.integer(v));
        row += buf;
        break;
      case SeriesColumn::Kind::text:
        row += c.text(v);
        break;
      case SeriesColumn::Kind::real:
        std::snprintf(buf, sizeof buf, "%.*g", c.digits, c.real(v));
        row += buf;
        break;
    }
  }
  return row + '\n';
}

}  // namespace clump2d
