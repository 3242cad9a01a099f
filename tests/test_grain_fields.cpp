// The field and column tables (core/grain_fields.hpp, run/series_columns.hpp): the grain table
// names every vector of GrainArrays, every field it marks for the state file comes back from one,
// the grains .vtp ranks are one array each, and the series text from the column table is the text
// the hand-written header, units and printf gave. Python views, scene dict, .vtp names and export:
// tests/python/test_grain_fields.py.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <unistd.h>

#include "core/grain_fields.hpp"
#include "core/state_io.hpp"
#include "engine_test_util.hpp"
#include "run/series_columns.hpp"

namespace clump2d {
namespace {

namespace fs = std::filesystem;

const char* const kScene =
    "[scene]\ndt = 1e-7\nsteps = 1\n"
    "[[grain]]\nelements = [[0.03, 0.05, 0.01], [0.045, 0.05, 0.01]]\n[[grain]]\nelements = [[0.09, 0.05, 0.01]]\n"
    "[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = 1e7\nks = 1e7\nmu = 0.5\n"
    "[[engine]]\ntype = \"leapfrog\"\n";

// GrainArrays holds nothing but its per-grain vectors: a vector added there and not to the table
// changes its size against the table's count.
TEST(GrainFields, TheTableNamesEveryVectorOfGrainArraysOnce) {
  EXPECT_EQ(sizeof(GrainArrays), grain_fields().size() * sizeof(std::vector<double>));
  std::set<std::string> names;
  for (const GrainField& f : grain_fields()) EXPECT_TRUE(names.insert(f.name).second) << f.name;
  for (const GrainField& f : grain_fields())
    for (const GrainField& g : grain_fields())
      if (&f != &g) {
        EXPECT_FALSE(f.member == g.member) << f.name << " and " << g.name << " are one vector";
      }
}

// Every field marked for the state file comes back from it with the values saved (values made
// distinct per field and grain); the others (forces) come back as 0.
TEST(GrainFields, EveryStateFieldComesBackFromTheStateFile) {
  LoadedScene a = test::load(kScene);
  GrainArrays& g = a.scene.grains;
  int k = 0;
  for (const GrainField& f : grain_fields()) {
    ++k;
    if (auto* m = std::get_if<std::vector<double> GrainArrays::*>(&f.member))
      for (std::size_t i = 0; i < g.size(); ++i) (g.**m)[i] = (g.**m)[i] * 1.5 + 0.25 * k * static_cast<double>(i + 1);
  }
  const fs::path path = fs::temp_directory_path() / ("clump2d_grain_fields_" + std::to_string(::getpid()) + ".state");
  save_state_file(a.scene, path);
  LoadedScene b = test::load(kScene);
  load_state_file(b.scene, path, StateUse::mechanics);
  fs::remove(path);
  for (const GrainField& f : grain_fields())
    std::visit(
        [&](auto m) {
          if (f.outputs & kGrainState) {
            EXPECT_EQ(b.scene.grains.*m, a.scene.grains.*m) << "grains." << f.name << " is not carried by the state file";
          } else {
            ASSERT_EQ((b.scene.grains.*m).size(), g.size()) << f.name;
            for (auto v : b.scene.grains.*m) EXPECT_EQ(v, 0) << f.name << " is not reset on load";
          }
        },
        f.member);
}

// The .vtp ranks: 0..n-1, each one array (a 2-vector's two parts share theirs, adjacent in the
// table), the derived arrays' ranks left free.
TEST(GrainFields, EachVtkRankIsOneArray) {
  std::map<int, std::string> by_rank{{kVtkRankGrainId, "grain"}, {kVtkRankVelocity, "velocity"},
                                     {kVtkRankDisplacement, "displacement"}};
  const auto fields = grain_fields();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const GrainField& f = fields[i];
    if (f.vtk.rank < 0) continue;
    if (f.vtk.part == GrainVtk::Part::vector_y) {
      ASSERT_GT(i, 0u);
      EXPECT_EQ(fields[i - 1].vtk.part, GrainVtk::Part::vector_x) << f.name;
      EXPECT_EQ(fields[i - 1].vtk.rank, f.vtk.rank) << f.name;
      continue;
    }
    EXPECT_TRUE(by_rank.emplace(f.vtk.rank, f.vtk.name).second) << f.name << " takes rank " << f.vtk.rank << " of "
                                                                << by_rank[f.vtk.rank];
  }
  int expected = 0;
  for (const auto& [rank, name] : by_rank) EXPECT_EQ(rank, expected++) << name;
}

TEST(SeriesColumns, HeaderAndUnitsComeFromTheTable) {
  std::string header;
  for (const SeriesColumn& c : series_columns()) {
    if (!header.empty()) header += ',';
    header += c.name;
  }
  EXPECT_EQ(series_header(), header);
  const auto units = nlohmann::ordered_json::parse(series_units_json());
  ASSERT_EQ(units.size(), series_columns().size());
  std::size_t i = 0;
  for (const auto& [name, unit] : units.items()) {
    EXPECT_EQ(name, series_columns()[i].name);
    EXPECT_EQ(unit.get<std::string>(), series_columns()[i].unit);
    ++i;
  }
}

// The row text of the table against the printf it replaced, digit for digit.
TEST(SeriesColumns, TheRowIsTheTextOfTheFormerPrintf) {
  SeriesRowValues v;
  v.step = 123456789012LL;
  v.stage = "shear";
  double x = 0.1234567890123456789;
  for (double* p : {&v.time, &v.o.eps_xx, &v.o.eps_yy, &v.o.eps_a, &v.o.eps_v, &v.o.sxx, &v.o.syy, &v.o.sxy, &v.o.p,
                    &v.o.q, &v.o.sin_phi, &v.o.sxx_wall, &v.o.syy_wall, &v.o.coordination, &v.o.unbalanced,
                    &v.o.kinetic, &v.o.solid_fraction, &v.elastic, &v.energy.boundary_work, &v.energy.gravity_work,
                    &v.energy.friction_dissipation, &v.energy.viscous_dissipation,
                    &v.energy.local_damping_dissipation, &v.energy.dashpot_dissipation, &v.energy_error, &v.dt,
                    &v.max_overlap_ratio}) {
    *p = x;
    x = -x * 37.0 / 3.0;
  }
  const Observation& o = v.o;
  const EnergyLedger& e = v.energy;
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "%lld,%.10g,%s,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.6g,%.6g,%.10g,%.8g,"
                "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.6g,%.6g,%.6g\n",
                v.step, v.time, v.stage.c_str(), o.eps_xx, o.eps_yy, o.eps_a, o.eps_v, o.sxx, o.syy, o.sxy, o.p, o.q,
                o.sin_phi, o.sxx_wall, o.syy_wall, o.coordination, o.unbalanced, o.kinetic, o.solid_fraction, v.elastic,
                e.boundary_work, e.gravity_work, e.friction_dissipation, e.viscous_dissipation, e.local_damping_dissipation,
                e.dashpot_dissipation, v.energy_error, v.dt, v.max_overlap_ratio);
  EXPECT_EQ(format_series_row(v), std::string(buf));
}

}  // namespace
}  // namespace clump2d
