// VTK XML PolyData files (.vtp) and the ParaView collection (.pvd) that makes a series of them one
// time series. Format: VTK's "VTK File Formats", XML version 1.0, header_type UInt64, little
// endian, every array in one raw appended block (binary, no base64, no compression): what VTK's
// vtkXMLPolyDataReader and ParaView read directly. A dataset holds one kind of cell, vertices
// (one per point, for a Glyph filter) or lines, so that its cell data has one value per line.
// The 2-D scene sits in the plane z = 0; in-plane vectors get z = 0, and spins and torques (about
// z) are scalars.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/math2.hpp"

namespace clump2d {

class PolyData {
 public:
  enum class Cells { vertices, lines };
  explicit PolyData(Cells cells) : cells_(cells) {}

  // A point in the plane (m); returns its index.
  std::int64_t add_point(Vec2 p);
  // A line cell through the given points (two for a segment, more for a polyline); lines only.
  void add_line(const std::vector<std::int64_t>& points);

  // Point data (one value per point) and cell data (one per line; vertices: per point as well).
  void point_scalars(const std::string& name, const std::vector<double>& v) { add(point_data_, name, v); }
  void point_vectors(const std::string& name, const std::vector<Vec2>& v) { add(point_data_, name, v); }
  void point_ints(const std::string& name, const std::vector<std::int32_t>& v) { add(point_data_, name, v); }
  void cell_scalars(const std::string& name, const std::vector<double>& v) { add(cell_data_, name, v); }
  void cell_vectors(const std::string& name, const std::vector<Vec2>& v) { add(cell_data_, name, v); }
  void cell_ints(const std::string& name, const std::vector<std::int32_t>& v) { add(cell_data_, name, v); }
  void cell_flags(const std::string& name, const std::vector<std::uint8_t>& v) { add(cell_data_, name, v); }

  // The simulated time (s) of the dataset, written as the FieldData array TimeValue (one Float64):
  // VTK's XML readers report it as the dataset's time, so a plain file series of .vtp files (no
  // .pvd) keeps the times in ParaView. Unset: no FieldData.
  void time_value(double seconds) { time_ = seconds; has_time_ = true; }

  std::size_t points() const { return xyz_.size() / 3; }
  std::size_t cell_count() const { return cells_ == Cells::vertices ? points() : line_offsets_.size(); }
  // The whole file: XML header and the appended block.
  std::string file_text() const;

 private:
  struct Array {
    std::string name, type;
    int components = 1;
    std::size_t tuples = 0;
    std::string bytes;
  };
  static void add(std::vector<Array>& to, const std::string& name, const std::vector<double>& v);
  static void add(std::vector<Array>& to, const std::string& name, const std::vector<Vec2>& v);
  static void add(std::vector<Array>& to, const std::string& name, const std::vector<std::int32_t>& v);
  static void add(std::vector<Array>& to, const std::string& name, const std::vector<std::uint8_t>& v);

  Cells cells_;
  double time_ = 0.0;
  bool has_time_ = false;
  std::vector<double> xyz_;
  std::vector<std::int64_t> line_points_, line_offsets_;
  std::vector<Array> point_data_, cell_data_;
};

// Writes the dataset to `path` through a temporary file and a rename (OutputError on failure).
void write_vtp(const PolyData& data, const std::filesystem::path& path);

// One entry of a .pvd collection: the simulated time (s) and the file, relative to the .pvd.
struct PvdEntry {
  double time = 0.0;
  std::string file;
};
std::string pvd_text(const std::vector<PvdEntry>& entries);
// One entry's line of pvd_text, and the closing tags that follow the last one.
std::string pvd_line(const PvdEntry& e);
extern const char* const kPvdTail;
// Appends one entry to a collection of `bytes` bytes that this process wrote (pvd_text, then
// appends): the entry's line and the closing tags overwrite the old closing tags in place, so the
// cost of a frame does not grow with the frames before it and the file stays a complete
// collection after every append. A file that is not the one written (another size, not a regular
// file) is rewritten whole from `entries` instead (which must include `e`). Returns the new size.
std::uintmax_t append_pvd_entry(const std::filesystem::path& path, std::uintmax_t bytes, const PvdEntry& e,
                                const std::vector<PvdEntry>& entries);
// The entries of a .pvd this program wrote (an absent file: none). A resumed run reads them back
// to continue the collection. Refused (InputError naming the file, the line and the reason): a
// path that is not a regular file, a DataSet line without its timestep or file, a timestep that
// is not a finite number. A last DataSet line cut short (a kill during an append) is dropped.
std::vector<PvdEntry> read_pvd(const std::filesystem::path& path);

}  // namespace clump2d
