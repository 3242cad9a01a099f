// Reading and writing the CSV files of a saved assembly (assembly.hpp, assembly_csv.hpp).
#include "shapes/assembly_csv.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/csv.hpp"
#include "core/input_error.hpp"
#include "core/output_target.hpp"
#include "core/input_file.hpp"
#include "core/state_io.hpp"
#include "geometry/disc_union.hpp"
#include "shapes/assembly.hpp"

namespace clump2d {

namespace {

// A whole field as a number: "1.5x", "" and "1e999" are refused (std::stod alone accepts the
// first, and the file would carry a silent error).
double number_field(const std::string& text) {
  std::size_t used = 0;
  const double v = std::stod(text, &used);
  while (used < text.size() && (text[used] == ' ' || text[used] == '\r')) ++used;
  if (used != text.size()) throw std::invalid_argument("trailing characters");
  return v;
}

int integer_field(const std::string& text) {
  const double v = number_field(text);
  if (!(v >= -2147483648.0 && v <= 2147483647.0) || v != std::floor(v)) throw std::invalid_argument("not an integer");
  return static_cast<int>(v);
}

// The columns a mixture's types file (v2) adds after the 13 of v1.
const char* const kV2Columns[] = {"decomposition", "descriptor_tolerance", "units", "d_eq_m"};

// Shape names become file names (<shape>_<series>.csv in the outline library): no directories.
bool plain_name(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find_first_of(std::string("/\\\0", 3)) == std::string::npos;
}

}  // namespace

SavedGrains read_grains_file(const std::filesystem::path& file) {
  check_input_file(file, "assembly file", kMaxAssemblyBytes);
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "", "cannot open assembly file");
  SavedGrains s;
  std::string line;
  std::vector<std::string> header;
  int lineno = 0;
  auto fail = [&](const std::string& why) { return InputError(file.string(), "", "line " + std::to_string(lineno) + ": " + why); };
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    if (line[0] == '#') {
      // A mixture's entry lines carry paths and names, not the cell: kept verbatim, not parsed.
      if (line.rfind("# mixture ", 0) == 0 || line.rfind("# shape ", 0) == 0) {
        s.notes.push_back(line.substr(2));
        continue;
      }
      std::istringstream kv(line.substr(1));
      std::string tok;
      while (kv >> tok) {
        auto eq = tok.find('=');
        if (eq == std::string::npos) continue;
        std::string k = tok.substr(0, eq), v = tok.substr(eq + 1);
        try {
          if (k == "cell_x_m") s.cell_x = number_field(v);
          if (k == "cell_y_m") s.cell_y = number_field(v);
        } catch (const std::exception&) {
          throw fail("malformed " + k);
        }
        if (k == "boundary") s.boundary = v;
        if (k == "series") s.series = v;
      }
      continue;
    }
    std::vector<std::string> f = split_csv_line(line);
    if (header.empty()) {
      header = f;
      continue;
    }
    if (f.size() != header.size())
      throw fail(std::to_string(f.size()) + " fields, header has " + std::to_string(header.size()));
    SavedGrain g;
    try {
      for (std::size_t c = 0; c < f.size(); ++c) {
        const std::string& h = header[c];
        if (h == "type") g.type = integer_field(f[c]);
        else if (h == "shape") g.shape = f[c];
        else if (h == "series") g.series = f[c];
        else if (h == "x_m") g.x = number_field(f[c]);
        else if (h == "y_m") g.y = number_field(f[c]);
        else if (h == "angle_rad") g.angle = number_field(f[c]);
        else if (h == "scale") g.scale = number_field(f[c]);
      }
    } catch (const std::exception&) {
      throw fail("malformed number");
    }
    if (!std::isfinite(g.x) || !std::isfinite(g.y) || !std::isfinite(g.angle) || std::fabs(g.x) > kMaxCoordinate ||
        std::fabs(g.y) > kMaxCoordinate || std::fabs(g.angle) > 1e6)
      throw fail("x_m, y_m and angle_rad must be finite (|x|, |y| <= 1e6 m, |angle| <= 1e6 rad)");
    // A grain 1e-6 to 1e6 times its library size: far outside, areas and cell counts leave the range.
    if (!(g.scale >= 1e-6 && g.scale <= 1e6)) throw fail("scale must be in [1e-6, 1e6]");
    if (!plain_name(g.shape)) throw fail("shape '" + g.shape + "' is not a plain name (no directory separators)");
    s.grains.push_back(g);
  }
  for (const char* need : {"type", "shape", "x_m", "y_m", "angle_rad", "scale"})
    if (std::find(header.begin(), header.end(), need) == header.end())
      throw InputError(file.string(), "", std::string("missing column '") + need + "'");
  if (!(s.cell_x > 0 && s.cell_y > 0) || !std::isfinite(s.cell_x) || !std::isfinite(s.cell_y) ||
      s.cell_x > kMaxCoordinate || s.cell_y > kMaxCoordinate)
    throw InputError(file.string(), "", "missing or out-of-range '# cell_x_m=... cell_y_m=...' line (0 < size <= 1e6 m)");
  return s;
}

std::filesystem::path types_file_for(const std::filesystem::path& grains_file) {
  std::filesystem::path p = grains_file;
  std::string stem = p.stem().string();
  return p.replace_filename(stem + ".types.csv");
}

Assembly read_assembly_csv(const std::filesystem::path& file, const std::string& scene_file) {
  SavedGrains s = read_grains_file(file);
  Assembly a;
  a.cell_x = s.cell_x;
  a.cell_y = s.cell_y;
  a.boundary = s.boundary;
  a.series = s.series;
  a.notes = s.notes;
  std::filesystem::path tf = types_file_for(file);
  check_input_file(tf, "assembly types file", kMaxAssemblyBytes, scene_file.empty() ? tf.string() : scene_file,
                   scene_file.empty() ? "" : "assembly.file");
  std::ifstream in(tf);
  if (!in) throw InputError(scene_file.empty() ? tf.string() : scene_file, "", "cannot open the types file '" + tf.string() + "'");
  std::string line;
  std::vector<std::string> header;
  std::size_t columns = 0;  // 13 (v1), or 17 (v2, a mixture's: the v1 columns, then kV2Columns)
  std::vector<double> deq_of;  // v2: each type's drawn equivalent diameter, m
  int lineno = 0;
  auto fail = [&](const std::string& why) { return InputError(tf.string(), "", "line " + std::to_string(lineno) + ": " + why); };
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f = split_csv_line(line);
    if (header.empty()) {
      header = f;
      columns = header.size();
      const bool v2 = columns == 17 && std::equal(std::begin(kV2Columns), std::end(kV2Columns), header.begin() + 13);
      if (columns != 13 && !v2)
        throw InputError(tf.string(), "", "unexpected header (want 13 columns, or 17 ending in "
                                          "decomposition,descriptor_tolerance,units,d_eq_m)");
      continue;
    }
    if (f.size() != columns) throw fail("want " + std::to_string(columns) + " fields");
    Circle c;
    try {
      int id = integer_field(f[0]);
      if (id == static_cast<int>(a.types.size())) {
        GrainType t;
        t.name = f[1];
        t.shape = f[2];
        t.series = f[3];
        t.outline_file = f[4];
        t.fidelity = number_field(f[5]);
        t.min_radius = number_field(f[6]);
        t.max_circles = integer_field(f[7]);
        t.scale = number_field(f[8]);
        if (columns == 17) {
          t.decomposition = f[13];
          t.descriptor_tolerance = number_field(f[14]);
          t.units = f[15];
          const double deq = number_field(f[16]);
          if (!(deq > 0.0 && deq <= kMaxCoordinate)) throw fail("d_eq_m must be in (0, 1e6] m");
          deq_of.push_back(deq);
        }
        a.types.push_back(t);
      } else if (a.types.empty() || id != static_cast<int>(a.types.size()) - 1) {
        throw fail("types must be numbered 0, 1, ... in order");
      }
      c = {number_field(f[10]), number_field(f[11]), number_field(f[12])};
    } catch (const InputError&) {
      throw;
    } catch (const std::exception&) {
      throw fail("malformed field");
    }
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !(c.r > 0.0) || !std::isfinite(c.r) ||
        std::fabs(c.x) > kMaxCoordinate || std::fabs(c.y) > kMaxCoordinate || c.r > kMaxCoordinate)
      throw fail("circle x_m, y_m must be finite and r_m positive (all within 1e6 m)");
    if (a.types.back().circles.size() >= kMaxElementsPerGrain)
      throw fail("type " + std::to_string(a.types.size() - 1) + " has more than " + std::to_string(kMaxElementsPerGrain) +
                 " circles, the limit per grain (core/input_file.hpp)");
    a.types.back().circles.push_back(c);
  }
  for (std::size_t k = 0; k < a.types.size(); ++k) {
    GrainType& t = a.types[k];
    UnionProperties u = disc_union_properties(t.circles);
    t.area = u.area;
    // v1 files have no d_eq of their own: that of the union, as always (saved runs stay byte-identical).
    t.equivalent_diameter = deq_of.empty() ? equivalent_diameter(u.area) : deq_of[k];
    for (const Circle& c : t.circles) t.bounding_radius = std::max(t.bounding_radius, std::hypot(c.x, c.y) + c.r);
  }
  for (const SavedGrain& g : s.grains) {
    if (g.type < 0 || g.type >= static_cast<int>(a.types.size()))
      throw InputError(file.string(), "", "grain refers to type " + std::to_string(g.type) + " not in " + tf.string());
    a.grains.push_back({g.type, g.x, g.y, g.angle});
  }
  a.report.solid_fraction = assembly_solid_fraction(a);
  return a;
}

std::filesystem::path checked_save_target(const std::string& save, const std::filesystem::path& scene_dir,
                                          const std::string& scene_file,
                                          const std::vector<std::filesystem::path>& assembly_inputs) {
  std::filesystem::path out = save;
  if (out.is_relative()) out = scene_dir / out;
  std::error_code ec;
  auto same_file = [&](const std::filesystem::path& x, const std::filesystem::path& y) {
    return std::filesystem::exists(x, ec) && std::filesystem::exists(y, ec) && std::filesystem::equivalent(x, y, ec);
  };
  std::vector<std::filesystem::path> inputs = {scene_file};
  for (const std::filesystem::path& in : assembly_inputs) {
    inputs.push_back(in);
    inputs.push_back(types_file_for(in));
  }
  for (const std::filesystem::path& in : inputs)
    for (const std::filesystem::path& o : {out, types_file_for(out)})
      if (same_file(in, o))
        throw InputError(scene_file, "assembly.save",
                         "'" + o.string() + "' is an input of this scene (" + in.string() + "): it would be overwritten");
  for (const std::filesystem::path& o : {out, types_file_for(out)}) check_output_target(o, scene_file, "assembly.save");
  return out;
}

void write_assembly_csv(const Assembly& a, const std::filesystem::path& file) {
  // A mixture's files say which entry every grain is and how it was decomposed (types file v2);
  // the library form keeps v1, byte for byte.
  const bool v2 = a.series == "mixture";
  std::ostringstream g;
  g.precision(17);
  g << "# clump2d assembly " << (v2 ? "v2" : "v1")
    << ": one row per grain; world centroid (disc-union centroid) in m, angle in rad\n"
    << "# cell_x_m=" << a.cell_x << " cell_y_m=" << a.cell_y << " boundary=" << a.boundary << " series=" << a.series
    << " grains=" << a.grains.size() << " types=" << a.types.size() << "\n"
    << "# types and circles: " << types_file_for(file).filename().string() << "\n";
  for (const std::string& note : a.notes) g << "# " << note << "\n";
  g << "grain,type,shape,series,x_m,y_m,angle_rad,scale,d_eq_m\n";
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    const PlacedGrain& p = a.grains[i];
    const GrainType& t = a.types[p.type];
    g << i << "," << p.type << "," << t.shape << "," << t.series << "," << p.x << "," << p.y << "," << p.angle << ","
      << t.scale << "," << t.equivalent_diameter << "\n";
  }
  std::ostringstream t;
  t.precision(17);
  t << "# clump2d grain types" << (v2 ? " v2" : "")
    << ": one row per circle, body frame (origin at the disc-union centroid), m\n"
    << "type,name,shape,series,outline_file,fidelity,min_radius,max_circles,scale,circle,x_m,y_m,r_m";
  if (v2)
    for (const char* col : kV2Columns) t << "," << col;
  t << "\n";
  for (std::size_t k = 0; k < a.types.size(); ++k) {
    const GrainType& ty = a.types[k];
    for (std::size_t c = 0; c < ty.circles.size(); ++c) {
      t << k << "," << ty.name << "," << ty.shape << "," << ty.series << "," << ty.outline_file << "," << ty.fidelity
        << "," << ty.min_radius << "," << ty.max_circles << "," << ty.scale << "," << c << "," << ty.circles[c].x
        << "," << ty.circles[c].y << "," << ty.circles[c].r;
      if (v2)
        t << "," << ty.decomposition << "," << ty.descriptor_tolerance << "," << ty.units << ","
          << ty.equivalent_diameter;
      t << "\n";
    }
  }
  write_file_atomic(types_file_for(file), t.str());
  write_file_atomic(file, g.str());
}

}  // namespace clump2d
