// Reading and writing the CSV files of a saved assembly (assembly.hpp, assembly_csv.hpp).
#include "shapes/assembly_csv.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/csv.hpp"
#include "core/input_error.hpp"
#include "core/state_io.hpp"
#include "geometry/disc_union.hpp"
#include "shapes/assembly.hpp"

namespace clump2d {

SavedGrains read_grains_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "", "cannot open assembly file");
  SavedGrains s;
  std::string line;
  std::vector<std::string> header;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    if (line[0] == '#') {
      std::istringstream kv(line.substr(1));
      std::string tok;
      while (kv >> tok) {
        auto eq = tok.find('=');
        if (eq == std::string::npos) continue;
        std::string k = tok.substr(0, eq), v = tok.substr(eq + 1);
        if (k == "cell_x_m") s.cell_x = std::stod(v);
        if (k == "cell_y_m") s.cell_y = std::stod(v);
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
      throw InputError(file.string(), "", "line " + std::to_string(lineno) + ": " + std::to_string(f.size()) +
                                              " fields, header has " + std::to_string(header.size()));
    SavedGrain g;
    try {
      for (std::size_t c = 0; c < f.size(); ++c) {
        const std::string& h = header[c];
        if (h == "type") g.type = std::stoi(f[c]);
        else if (h == "shape") g.shape = f[c];
        else if (h == "series") g.series = f[c];
        else if (h == "x_m") g.x = std::stod(f[c]);
        else if (h == "y_m") g.y = std::stod(f[c]);
        else if (h == "angle_rad") g.angle = std::stod(f[c]);
        else if (h == "scale") g.scale = std::stod(f[c]);
      }
    } catch (const std::exception&) {
      throw InputError(file.string(), "", "line " + std::to_string(lineno) + ": malformed number");
    }
    s.grains.push_back(g);
  }
  for (const char* need : {"type", "shape", "x_m", "y_m", "angle_rad", "scale"})
    if (std::find(header.begin(), header.end(), need) == header.end())
      throw InputError(file.string(), "", std::string("missing column '") + need + "'");
  if (!(s.cell_x > 0 && s.cell_y > 0)) throw InputError(file.string(), "", "missing '# cell_x_m=... cell_y_m=...' line");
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
  std::filesystem::path tf = types_file_for(file);
  std::ifstream in(tf);
  if (!in) throw InputError(scene_file.empty() ? tf.string() : scene_file, "", "cannot open the types file '" + tf.string() + "'");
  std::string line;
  std::vector<std::string> header;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f = split_csv_line(line);
    if (header.empty()) {
      header = f;
      if (header.size() != 13) throw InputError(tf.string(), "", "unexpected header (want 13 columns)");
      continue;
    }
    if (f.size() != 13) throw InputError(tf.string(), "", "line " + std::to_string(lineno) + ": want 13 fields");
    try {
      int id = std::stoi(f[0]);
      if (id == static_cast<int>(a.types.size())) {
        GrainType t;
        t.name = f[1];
        t.shape = f[2];
        t.series = f[3];
        t.outline_file = f[4];
        t.fidelity = std::stod(f[5]);
        t.min_radius = std::stod(f[6]);
        t.max_circles = std::stoi(f[7]);
        t.scale = std::stod(f[8]);
        a.types.push_back(t);
      } else if (id != static_cast<int>(a.types.size()) - 1) {
        throw InputError(tf.string(), "", "line " + std::to_string(lineno) + ": types must be numbered 0, 1, ... in order");
      }
      a.types.back().circles.push_back({std::stod(f[10]), std::stod(f[11]), std::stod(f[12])});
    } catch (const InputError&) {
      throw;
    } catch (const std::exception&) {
      throw InputError(tf.string(), "", "line " + std::to_string(lineno) + ": malformed field");
    }
  }
  for (GrainType& t : a.types) {
    UnionProperties u = disc_union_properties(t.circles);
    t.area = u.area;
    t.equivalent_diameter = equivalent_diameter(u.area);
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

void write_assembly_csv(const Assembly& a, const std::filesystem::path& file) {
  std::ostringstream g;
  g.precision(17);
  g << "# clump2d assembly v1: one row per grain; world centroid (disc-union centroid) in m, angle in rad\n"
    << "# cell_x_m=" << a.cell_x << " cell_y_m=" << a.cell_y << " boundary=" << a.boundary << " series=" << a.series
    << " grains=" << a.grains.size() << " types=" << a.types.size() << "\n"
    << "# types and circles: " << types_file_for(file).filename().string() << "\n"
    << "grain,type,shape,series,x_m,y_m,angle_rad,scale,d_eq_m\n";
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    const PlacedGrain& p = a.grains[i];
    const GrainType& t = a.types[p.type];
    g << i << "," << p.type << "," << t.shape << "," << t.series << "," << p.x << "," << p.y << "," << p.angle << ","
      << t.scale << "," << t.equivalent_diameter << "\n";
  }
  std::ostringstream t;
  t.precision(17);
  t << "# clump2d grain types: one row per circle, body frame (origin at the disc-union centroid), m\n"
    << "type,name,shape,series,outline_file,fidelity,min_radius,max_circles,scale,circle,x_m,y_m,r_m\n";
  for (std::size_t k = 0; k < a.types.size(); ++k) {
    const GrainType& ty = a.types[k];
    for (std::size_t c = 0; c < ty.circles.size(); ++c)
      t << k << "," << ty.name << "," << ty.shape << "," << ty.series << "," << ty.outline_file << "," << ty.fidelity
        << "," << ty.min_radius << "," << ty.max_circles << "," << ty.scale << "," << c << "," << ty.circles[c].x
        << "," << ty.circles[c].y << "," << ty.circles[c].r << "\n";
  }
  write_file_atomic(types_file_for(file), t.str());
  write_file_atomic(file, g.str());
}

}  // namespace clump2d
