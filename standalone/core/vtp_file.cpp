#include "core/vtp_file.hpp"

#include <bit>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/input_error.hpp"
#include "core/state_io.hpp"

namespace clump2d {

// The appended block is the arrays' bytes as this machine holds them, declared little endian.
static_assert(std::endian::native == std::endian::little, "vtp_file writes little-endian raw data");

namespace {

template <class T>
std::string raw_bytes(const T* data, std::size_t n) {
  std::string out(n * sizeof(T), '\0');
  if (n > 0) std::memcpy(out.data(), data, out.size());
  return out;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

}  // namespace

std::int64_t PolyData::add_point(Vec2 p) {
  xyz_.insert(xyz_.end(), {p.x, p.y, 0.0});
  return static_cast<std::int64_t>(points()) - 1;
}

void PolyData::add_line(const std::vector<std::int64_t>& pts) {
  if (cells_ != Cells::lines) throw std::logic_error("PolyData::add_line on a vertex dataset");
  line_points_.insert(line_points_.end(), pts.begin(), pts.end());
  line_offsets_.push_back(static_cast<std::int64_t>(line_points_.size()));
}

void PolyData::add(std::vector<Array>& to, const std::string& name, const std::vector<double>& v) {
  to.push_back({name, "Float64", 1, v.size(), raw_bytes(v.data(), v.size())});
}

void PolyData::add(std::vector<Array>& to, const std::string& name, const std::vector<Vec2>& v) {
  std::vector<double> xyz;
  xyz.reserve(3 * v.size());
  for (const Vec2& a : v) xyz.insert(xyz.end(), {a.x, a.y, 0.0});
  to.push_back({name, "Float64", 3, v.size(), raw_bytes(xyz.data(), xyz.size())});
}

void PolyData::add(std::vector<Array>& to, const std::string& name, const std::vector<std::int32_t>& v) {
  to.push_back({name, "Int32", 1, v.size(), raw_bytes(v.data(), v.size())});
}

void PolyData::add(std::vector<Array>& to, const std::string& name, const std::vector<std::uint8_t>& v) {
  to.push_back({name, "UInt8", 1, v.size(), raw_bytes(v.data(), v.size())});
}

std::string PolyData::file_text() const {
  const std::size_t n_points = points(), n_cells = cell_count();
  for (const Array& a : point_data_)
    if (a.tuples != n_points) throw std::logic_error("vtp point array " + a.name + ": not one value per point");
  for (const Array& a : cell_data_)
    if (a.tuples != n_cells) throw std::logic_error("vtp cell array " + a.name + ": not one value per cell");
  // Vertices: cell i is point i.
  std::vector<std::int64_t> vert_points, vert_offsets;
  if (cells_ == Cells::vertices) {
    for (std::size_t i = 0; i < n_points; ++i) {
      vert_points.push_back(static_cast<std::int64_t>(i));
      vert_offsets.push_back(static_cast<std::int64_t>(i + 1));
    }
  }
  const auto& conn = cells_ == Cells::vertices ? vert_points : line_points_;
  const auto& offs = cells_ == Cells::vertices ? vert_offsets : line_offsets_;

  std::ostringstream head;
  std::string block;
  // tuples > 0: a FieldData array, which VTK sizes by NumberOfTuples (it has no points to count).
  auto array_xml = [&](const std::string& indent, const std::string& type, const std::string& name, int components,
                       const std::string& bytes, std::size_t tuples = 0) {
    head << indent << "<DataArray type=\"" << type << "\"";
    if (!name.empty()) head << " Name=\"" << xml_escape(name) << "\"";
    if (tuples > 0) head << " NumberOfTuples=\"" << tuples << "\"";
    head << " NumberOfComponents=\"" << components << "\" format=\"appended\" offset=\"" << block.size() << "\"/>\n";
    const std::uint64_t size = bytes.size();
    block.append(reinterpret_cast<const char*>(&size), sizeof size);
    block += bytes;
  };
  const char* kind = cells_ == Cells::vertices ? "Verts" : "Lines";
  head << "<?xml version=\"1.0\"?>\n"
       << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
       << "  <PolyData>\n";
  if (has_time_) {
    head << "    <FieldData>\n";
    array_xml("      ", "Float64", "TimeValue", 1, raw_bytes(&time_, 1), 1);
    head << "    </FieldData>\n";
  }
  head << "    <Piece NumberOfPoints=\"" << n_points << "\" NumberOfVerts=\"" << (cells_ == Cells::vertices ? n_cells : 0)
       << "\" NumberOfLines=\"" << (cells_ == Cells::lines ? n_cells : 0)
       << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  head << "      <PointData>\n";
  for (const Array& a : point_data_) array_xml("        ", a.type, a.name, a.components, a.bytes);
  head << "      </PointData>\n      <CellData>\n";
  for (const Array& a : cell_data_) array_xml("        ", a.type, a.name, a.components, a.bytes);
  head << "      </CellData>\n      <Points>\n";
  array_xml("        ", "Float64", "Points", 3, raw_bytes(xyz_.data(), xyz_.size()));
  head << "      </Points>\n      <" << kind << ">\n";
  array_xml("        ", "Int64", "connectivity", 1, raw_bytes(conn.data(), conn.size()));
  array_xml("        ", "Int64", "offsets", 1, raw_bytes(offs.data(), offs.size()));
  head << "      </" << kind << ">\n    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";
  return head.str() + block + "\n  </AppendedData>\n</VTKFile>\n";
}

void write_vtp(const PolyData& data, const std::filesystem::path& path) { write_file_atomic(path, data.file_text()); }

std::string pvd_line(const PvdEntry& e) {
  // 17 significant digits: the time reads back as the same double (a resumed run rewrites the
  // collection from it, byte for byte).
  char time[32];
  std::snprintf(time, sizeof time, "%.17g", e.time);
  return std::string("    <DataSet timestep=\"") + time + "\" group=\"\" part=\"0\" file=\"" + xml_escape(e.file) + "\"/>\n";
}

const char* const kPvdTail = "  </Collection>\n</VTKFile>\n";

std::string pvd_text(const std::vector<PvdEntry>& entries) {
  std::string o = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                  "  <Collection>\n";
  for (const PvdEntry& e : entries) o += pvd_line(e);
  return o + kPvdTail;
}

}  // namespace clump2d
