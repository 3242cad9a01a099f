// Mixtures of own outlines and discs ([[assembly.shape]], issue 18 part 3): fractions by number
// (exact counts) and by mass (within one grain), units, the guards on the new keys, a saved mixture
// reloaded byte for byte, and `clump2d help scene` listing the keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/input_error.hpp"
#include "shapes/assembly.hpp"

using namespace clump2d;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  auto p = fs::temp_directory_path() / ("clump2d_test_mixture_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// An elongated seven-sided flake, about 30 x 13 mm (cases/outlines/flake.csv has the same vertices).
const double kFlakeMm[][2] = {{-15, -3}, {-8, -6.5}, {6, -5.5}, {15, -1}, {11, 5}, {-4, 6.5}, {-13, 3.5}};

// The flake with header `header`, coordinates in mm times `scale` (17 digits: the m file holds
// exactly the doubles the mm file becomes when read).
void write_flake(const fs::path& p, const std::string& header, double scale) {
  std::ostringstream o;
  o.precision(17);
  if (!header.empty()) o << header << "\n";
  for (const auto& v : kFlakeMm) o << v[0] * scale << "," << v[1] * scale << "\n";
  write(p, o.str());
}

// The [assembly] table of a TOML text ("[assembly]" and "[[assembly.shape]]" sections).
toml::table assembly_of(const std::string& text) {
  toml::table root = toml::parse(text);
  return *root["assembly"].as_table();
}

Assembly build(const std::string& text, const fs::path& dir) { return build_assembly(assembly_of(text), dir, "scene.toml"); }

struct Realized {
  std::vector<int> grains;
  std::vector<double> mass;  // fraction
  double largest = 0.0;      // largest grain area / total area
};

Realized realized(const Assembly& a, const std::vector<std::string>& names) {
  Realized r;
  r.grains.assign(names.size(), 0);
  r.mass.assign(names.size(), 0.0);
  double total = 0;
  for (const PlacedGrain& g : a.grains) {
    const GrainType& t = a.types[g.type];
    const auto k = std::find(names.begin(), names.end(), t.shape) - names.begin();
    EXPECT_LT(k, static_cast<long>(names.size())) << t.shape;
    if (k >= static_cast<long>(names.size())) continue;
    ++r.grains[k];
    r.mass[k] += t.area;
    total += t.area;
    r.largest = std::max(r.largest, t.area);
  }
  for (double& m : r.mass) m /= total;
  r.largest /= total;
  return r;
}

std::string expect_error(const std::string& text, const fs::path& dir, const std::string& key) {
  try {
    build(text, dir);
    ADD_FAILURE() << "accepted; wanted an error on " << key << " for\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "scene.toml");
    EXPECT_EQ(e.key(), key) << e.what();
    return e.what();
  }
  return "";
}

const char* kDiscFlake = R"(
[assembly]
count = 400
seed = 7
fraction_by = "%s"
[[assembly.shape]]
disc = true
fraction = 0.3
[[assembly.shape]]
outline = "flake.csv"
units = "mm"
fraction = 0.7
)";

std::string disc_flake(const std::string& basis) {
  char buf[512];
  std::snprintf(buf, sizeof buf, kDiscFlake, basis.c_str());
  return buf;
}

}  // namespace

TEST(ShapesMixture, ByNumberExactCountsEveryEntryAcrossTheGsd) {
  const fs::path dir = temp_dir("number");
  write_flake(dir / "flake.csv", "x_mm,y_mm", 1.0);
  const Assembly a = build(disc_flake("number"), dir);
  ASSERT_EQ(a.grains.size(), 400u);
  EXPECT_EQ(a.series, "mixture");
  EXPECT_EQ(count_overlaps(a).pairs, 0);
  const Realized r = realized(a, {"disc", "flake"});
  // Largest remainder: 0.3 x 400 = 120 exactly.
  EXPECT_EQ(r.grains[0], 120);
  EXPECT_EQ(r.grains[1], 280);
  ASSERT_EQ(a.report.shares.size(), 2u);
  EXPECT_EQ(a.report.shares[0].grains, 120);
  EXPECT_NEAR(a.report.shares[1].mass_fraction, r.mass[1], 1e-12);
  // Both entries follow the one gsd: mean grain size of each within 3 % of the other's.
  double sum[2] = {0, 0};
  for (const PlacedGrain& g : a.grains) sum[a.types[g.type].shape == "flake"] += a.types[g.type].equivalent_diameter;
  EXPECT_NEAR(sum[0] / 120, sum[1] / 280, 0.03 * sum[1] / 280);
  for (const GrainType& t : a.types) {
    if (t.shape == "disc") {
      EXPECT_EQ(t.circles.size(), 1u);
      EXPECT_EQ(t.series, "disc");
    } else {
      EXPECT_EQ(t.series, "outline");
      EXPECT_EQ(t.outline_file, "flake.csv");
      EXPECT_EQ(t.units, "mm");
      EXPECT_EQ(t.decomposition, "greedy");
    }
  }
  // Deterministic for the seed.
  const Assembly b = build(disc_flake("number"), dir);
  ASSERT_EQ(b.grains.size(), a.grains.size());
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    EXPECT_EQ(a.grains[i].x, b.grains[i].x);
    EXPECT_EQ(a.types[a.grains[i].type].name, b.types[b.grains[i].type].name);
  }
  // Largest remainder when f n is not whole: 0.25, 0.25, 0.5 of 402 = 100.5, 100.5, 201; the one
  // leftover grain goes to the earlier of the tied remainders.
  const Assembly c = build(R"(
[assembly]
count = 402
[[assembly.shape]]
disc = true
fraction = 0.25
[[assembly.shape]]
outline = "flake.csv"
units = "mm"
fraction = 0.25
[[assembly.shape]]
outline = "flake.csv"
name = "fine_flake"
units = "mm"
fidelity = 0.01
fraction = 0.5
)",
                           dir);
  const Realized rc = realized(c, {"disc", "flake", "fine_flake"});
  EXPECT_EQ(rc.grains, (std::vector<int>{101, 100, 201}));
  for (const GrainType& t : c.types) {
    if (t.shape == "fine_flake") {
      EXPECT_EQ(t.fidelity, 0.01);
    }
  }
}

TEST(ShapesMixture, ByMassWithinOneGrain) {
  const fs::path dir = temp_dir("mass");
  write_flake(dir / "flake.csv", "x_mm,y_mm", 1.0);
  const Assembly a = build(disc_flake("mass"), dir);
  EXPECT_EQ(count_overlaps(a).pairs, 0);
  const Realized r = realized(a, {"disc", "flake"});
  // The stated rule: realized mass fractions within one largest grain's share of the total.
  EXPECT_LE(std::abs(r.mass[0] - 0.3), r.largest) << r.mass[0];
  EXPECT_LE(std::abs(r.mass[1] - 0.7), r.largest) << r.mass[1];
  EXPECT_LE(std::abs(r.mass[0] - 0.3), 1e-3) << r.mass[0];
  // By number the same scene would give 120 discs; by mass the count follows the areas.
  EXPECT_NE(r.grains[0], 120);
  EXPECT_EQ(a.report.fraction_by, "mass");
  EXPECT_NEAR(a.report.shares[0].mass_fraction, r.mass[0], 1e-12);
  // Three entries (a library outline too), 1000 grains, a wide gsd: still within one grain.
  const Assembly b = build(R"(
[assembly]
count = 1000
fraction_by = "mass"
gsd = [[5, 0], [20, 50], [60, 100]]
solid_fraction = 0.3
[[assembly.shape]]
outline = "cases/shapes/g07_high.csv"
units = "mm"
fraction = 0.5
[[assembly.shape]]
outline = "flake.csv"
units = "mm"
decomposition = "corners"
fraction = 0.45
[[assembly.shape]]
disc = true
fraction = 0.05
)",
                           dir);
  const Realized rb = realized(b, {"g07_high", "flake", "disc"});
  const double target[] = {0.5, 0.45, 0.05};
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(rb.mass[k] - target[k]), rb.largest) << k << ": " << rb.mass[k];
    // The walk ends on the smallest grains, so in practice the error is far below the bound:
    // measured 6e-5 here (largest grain 0.025 of the mass).
    EXPECT_LE(std::abs(rb.mass[k] - target[k]), 1e-3) << k << ": " << rb.mass[k];
  }
}

TEST(ShapesMixture, UnitsMmAndMGiveTheSameGrains) {
  const fs::path dir = temp_dir("units");
  write_flake(dir / "flake_mm.csv", "x_mm,y_mm", 1.0);
  write_flake(dir / "flake_m.csv", "x_m,y_m", 1e-3);
  write_flake(dir / "flake_plain.csv", "x,y", 1.0);    // a header that names no unit: units decides
  write_flake(dir / "flake_bare.csv", "", 1.0);        // no header at all
  for (const char* sizing : {"gsd", "native"}) {
    auto scene = [&](const std::string& file, const std::string& units) {
      return "[assembly]\ncount = 60\nsizing = \"" + std::string(sizing) + "\"\n[[assembly.shape]]\nname = \"flake\"\n" +
             "outline = \"" + file + "\"\nunits = \"" + units + "\"\n";
    };
    const Assembly mm = build(scene("flake_mm.csv", "mm"), dir);
    for (const auto& [file, units] : std::vector<std::pair<std::string, std::string>>{
             {"flake_m.csv", "m"}, {"flake_plain.csv", "mm"}, {"flake_bare.csv", "mm"}}) {
      const Assembly other = build(scene(file, units), dir);
      ASSERT_EQ(other.types.size(), mm.types.size()) << file << " " << sizing;
      for (std::size_t k = 0; k < mm.types.size(); ++k) {
        ASSERT_EQ(other.types[k].circles.size(), mm.types[k].circles.size());
        for (std::size_t c = 0; c < mm.types[k].circles.size(); ++c) {
          EXPECT_EQ(other.types[k].circles[c].x, mm.types[k].circles[c].x) << file << " " << sizing;
          EXPECT_EQ(other.types[k].circles[c].r, mm.types[k].circles[c].r) << file << " " << sizing;
        }
      }
      for (std::size_t i = 0; i < mm.grains.size(); ++i) EXPECT_EQ(other.grains[i].x, mm.grains[i].x);
    }
    if (std::string(sizing) == "native") {
      // At its own size the flake has d_eq 19.09 mm, whatever file it came from.
      EXPECT_NEAR(mm.types[0].equivalent_diameter, 0.0191, 0.0001);
      EXPECT_DOUBLE_EQ(mm.types[0].scale, 1.0);
    }
    // The same file read as metres is a 19 m grain: native sizing refuses it (wrong units).
    if (std::string(sizing) == "native")
      expect_error(scene("flake_plain.csv", "m"), dir, "assembly.shape[0].units");
  }
}

TEST(ShapesMixture, GuardsNameTheKey) {
  const fs::path dir = temp_dir("guards");
  write_flake(dir / "flake.csv", "x_mm,y_mm", 1.0);
  const std::string one = "[assembly]\ncount = 20\n[[assembly.shape]]\ndisc = true\nfraction = 0.5\n[[assembly.shape]]\n";
  // A header that disagrees with units.
  std::string what = expect_error(one + "outline = \"flake.csv\"\nunits = \"m\"\nfraction = 0.5\n", dir, "assembly.shape[1].units");
  EXPECT_NE(what.find("flake.csv"), std::string::npos) << what;
  EXPECT_NE(what.find("x_mm"), std::string::npos) << what;
  // Units are required with an outline (with or without a header naming one), and one of m, mm, um.
  expect_error(one + "outline = \"flake.csv\"\nfraction = 0.5\n", dir, "assembly.shape[1].units");
  write_flake(dir / "bare.csv", "", 1.0);
  what = expect_error(one + "outline = \"bare.csv\"\nfraction = 0.5\n", dir, "assembly.shape[1].units");
  EXPECT_NE(what.find("required with outline"), std::string::npos) << what;
  expect_error(one + "outline = \"flake.csv\"\nunits = \"inch\"\nfraction = 0.5\n", dir, "assembly.shape[1].units");
  // Fractions must sum to 1 within 1e-9.
  what = expect_error(one + "outline = \"flake.csv\"\nunits = \"mm\"\nfraction = 0.4\n", dir, "assembly.shape[*].fraction");
  EXPECT_NE(what.find("0.5 + 0.4"), std::string::npos) << what;
  expect_error(one + "outline = \"flake.csv\"\nunits = \"mm\"\nfraction = 0.500000002\n", dir, "assembly.shape[*].fraction");
  EXPECT_NO_THROW(build(one + "outline = \"flake.csv\"\nunits = \"mm\"\nfraction = 0.5000000002\n", dir));
  // A fraction is required with more than one entry, and in (0, 1].
  expect_error(one + "outline = \"flake.csv\"\nunits = \"mm\"\n", dir, "assembly.shape[1].fraction");
  expect_error(one + "outline = \"flake.csv\"\nunits = \"mm\"\nfraction = 0.0\n", dir, "assembly.shape[1].fraction");
  // Outline or disc, not both, not neither; disc = false is no shape.
  expect_error(one + "units = \"mm\"\nfraction = 0.5\n", dir, "assembly.shape[1]");
  expect_error(one + "disc = true\noutline = \"flake.csv\"\nfraction = 0.5\n", dir, "assembly.shape[1].disc");
  expect_error(one + "disc = false\nfraction = 0.5\n", dir, "assembly.shape[1].disc");
  // A disc takes no units, no decomposition keys, and has no native size.
  expect_error(one + "disc = true\nname = \"d2\"\nunits = \"mm\"\nfraction = 0.5\n", dir, "assembly.shape[1].units");
  expect_error(one + "disc = true\nname = \"d2\"\nfidelity = 0.01\nfraction = 0.5\n", dir, "assembly.shape[1].fidelity");
  expect_error("[assembly]\nsizing = \"native\"\n[[assembly.shape]]\ndisc = true\n", dir, "assembly.shape[0].disc");
  // Names: unique, plain.
  expect_error(one + "disc = true\nfraction = 0.5\n", dir, "assembly.shape[1].name");
  expect_error(one + "outline = \"flake.csv\"\nunits = \"mm\"\nname = \"a,b\"\nfraction = 0.5\n", dir, "assembly.shape[1].name");
  // Missing and broken outline files name the entry's outline key.
  expect_error(one + "outline = \"nope.csv\"\nunits = \"mm\"\nfraction = 0.5\n", dir, "assembly.shape[1].outline");
  write(dir / "line.csv", "x_mm,y_mm\n0,0\n1,1\n2,2\n");
  what = expect_error(one + "outline = \"line.csv\"\nunits = \"mm\"\nfraction = 0.5\n", dir, "assembly.shape[1].outline");
  EXPECT_NE(what.find("line.csv"), std::string::npos) << what;
  // Unknown keys list the valid ones; assembly-wide keys say where they belong.
  what = expect_error(one + "outline = \"flake.csv\"\nunits = \"mm\"\nfractoin = 0.5\n", dir, "assembly.shape[1].fractoin");
  EXPECT_NE(what.find("valid keys: outline, units, disc"), std::string::npos) << what;
  what = expect_error(one + "outline = \"flake.csv\"\nunits = \"mm\"\nfraction = 0.5\nfraction_by = \"mass\"\n", dir,
                      "assembly.shape[1].fraction_by");
  EXPECT_NE(what.find("is an [assembly] key"), std::string::npos) << what;
  what = expect_error(one + "outline = \"flake.csv\"\nunits = \"mm\"\nfraction = 0.5\ngsd = [[10, 0], [20, 100]]\n", dir,
                      "assembly.shape[1].gsd");
  EXPECT_NE(what.find("one gsd for the whole assembly"), std::string::npos) << what;
  // A comma in the outline path would break the types CSV (no quoting).
  fs::copy_file(dir / "flake.csv", dir / "a,b.csv");
  expect_error(one + "outline = \"a,b.csv\"\nunits = \"mm\"\nfraction = 0.5\n", dir, "assembly.shape[1].outline");
  // The library form's keys, file and from do not mix with entries; fraction_by needs entries.
  expect_error("[assembly]\nseries = \"round\"\n[[assembly.shape]]\ndisc = true\n", dir, "assembly.series");
  expect_error("[assembly]\nshapes = [\"g01\"]\n[[assembly.shape]]\ndisc = true\n", dir, "assembly.shapes");
  expect_error("[assembly]\nfile = \"x.csv\"\n[[assembly.shape]]\ndisc = true\n", dir, "assembly.shape");
  expect_error("[assembly]\nfrom = \"x.csv\"\n[[assembly.shape]]\ndisc = true\n", dir, "assembly.from");
  expect_error("[assembly]\nfraction_by = \"mass\"\n", dir, "assembly.fraction_by");
  expect_error("[assembly]\nshape = [1, 2]\n", dir, "assembly.shape");
  // A swap (from) of a saved mixture is refused: its grains have no library shape.
  Assembly m = build("[assembly]\ncount = 20\n[[assembly.shape]]\ndisc = true\n", dir);
  write_assembly_csv(m, dir / "mix.csv");
  what = expect_error("[assembly]\nfrom = \"mix.csv\"\nseries = \"round\"\n", dir, "assembly.from");
  EXPECT_NE(what.find("file ="), std::string::npos) << what;
}

TEST(ShapesMixture, SavedAndReloadedByteForByte) {
  const fs::path dir = temp_dir("reload");
  write_flake(dir / "flake.csv", "x_mm,y_mm", 1.0);
  const Assembly a = build(disc_flake("mass"), dir);
  fs::create_directories(dir / "first");
  fs::create_directories(dir / "second");
  write_assembly_csv(a, dir / "first" / "mix.csv");
  const std::string grains = read(dir / "first" / "mix.csv"), types = read(dir / "first" / "mix.types.csv");
  EXPECT_NE(grains.find("series=mixture"), std::string::npos);
  EXPECT_NE(grains.find("# shape 1 name=flake outline=flake.csv units=mm decomposition=greedy"), std::string::npos) << grains;
  EXPECT_NE(types.find(",decomposition,descriptor_tolerance,units,d_eq_m\n"), std::string::npos);
  const Assembly b = build("[assembly]\nfile = \"first/mix.csv\"\n", dir);
  ASSERT_EQ(b.grains.size(), a.grains.size());
  ASSERT_EQ(b.types.size(), a.types.size());
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    EXPECT_EQ(b.grains[i].type, a.grains[i].type);
    EXPECT_EQ(b.grains[i].x, a.grains[i].x);
    EXPECT_EQ(b.grains[i].y, a.grains[i].y);
    EXPECT_EQ(b.grains[i].angle, a.grains[i].angle);
  }
  for (std::size_t k = 0; k < a.types.size(); ++k) {
    EXPECT_EQ(b.types[k].name, a.types[k].name);
    EXPECT_EQ(b.types[k].shape, a.types[k].shape);
    EXPECT_EQ(b.types[k].equivalent_diameter, a.types[k].equivalent_diameter);
    ASSERT_EQ(b.types[k].circles.size(), a.types[k].circles.size());
    for (std::size_t c = 0; c < a.types[k].circles.size(); ++c) {
      EXPECT_EQ(b.types[k].circles[c].x, a.types[k].circles[c].x);
      EXPECT_EQ(b.types[k].circles[c].y, a.types[k].circles[c].y);
      EXPECT_EQ(b.types[k].circles[c].r, a.types[k].circles[c].r);
    }
  }
  write_assembly_csv(b, dir / "second" / "mix.csv");
  EXPECT_EQ(read(dir / "second" / "mix.csv"), grains);
  EXPECT_EQ(read(dir / "second" / "mix.types.csv"), types);
}

TEST(ShapesMixture, LibraryOutlineEntryDecomposesAsTheSeriesForm) {
  // An entry naming a library file is decomposed exactly as the series form decomposes that shape:
  // the same circles at every size both draw.
  const fs::path dir = temp_dir("library");
  const Assembly series = build("[assembly]\ncount = 200\nshapes = [\"g07\"]\n", dir);
  const Assembly mix = build("[assembly]\ncount = 200\n[[assembly.shape]]\noutline = \"cases/shapes/g07_high.csv\"\nunits = \"mm\"\n", dir);
  int compared = 0;
  for (const GrainType& t : mix.types)
    for (const GrainType& s : series.types) {
      if (s.equivalent_diameter != t.equivalent_diameter) continue;
      ++compared;
      ASSERT_EQ(s.circles.size(), t.circles.size());
      for (std::size_t c = 0; c < s.circles.size(); ++c) {
        EXPECT_EQ(s.circles[c].x, t.circles[c].x);
        EXPECT_EQ(s.circles[c].r, t.circles[c].r);
      }
      EXPECT_DOUBLE_EQ(s.scale, t.scale);
    }
  EXPECT_GE(compared, 10);
}

TEST(ShapesMixture, CircleRegionAndWallBox) {
  const fs::path dir = temp_dir("regions");
  write_flake(dir / "flake.csv", "x_mm,y_mm", 1.0);
  for (const char* extra : {"region = \"circle\"\n", "boundary = \"walls\"\n"}) {
    const Assembly a = build("[assembly]\ncount = 120\n" + std::string(extra) +
                                 "[[assembly.shape]]\ndisc = true\nfraction = 0.5\n[[assembly.shape]]\noutline = "
                                 "\"flake.csv\"\nunits = \"mm\"\nfraction = 0.5\n",
                             dir);
    const OverlapCount oc = count_overlaps(a);
    EXPECT_EQ(oc.pairs, 0) << extra;
    EXPECT_EQ(oc.wall_hits, 0) << extra;
  }
}

TEST(ShapesMixture, HelpSceneListsEveryAssemblyKey) {
  const fs::path out = temp_dir("help") / "help.txt";
  const std::string cmd = (fs::path(CLUMP2D_BINARY_DIR) / "bin" / "clump2d").string() + " help scene > " + out.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string text = read(out);
  const auto assembly = text.find("\n[assembly]"), shape = text.find("\n[[assembly.shape]]");
  ASSERT_NE(assembly, std::string::npos) << text;
  ASSERT_NE(shape, std::string::npos) << text;
  ASSERT_LT(assembly, shape);
  for (const AssemblyKey& k : assembly_keys()) {
    const auto at = text.find("\n  " + std::string(k.name) + " (" + k.type + ", " + k.unit + ")  default " + k.default_value, assembly);
    EXPECT_TRUE(at != std::string::npos && at < shape) << k.name;
  }
  for (const AssemblyKey& k : assembly_shape_keys())
    EXPECT_NE(text.find("\n  " + std::string(k.name) + " (" + k.type + ", " + k.unit + ")  default " + k.default_value, shape),
              std::string::npos)
        << k.name;
  EXPECT_NE(text.find("bounds m, mm, um"), std::string::npos);
}
