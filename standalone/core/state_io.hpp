// The engine's own restartable state format: a little-endian binary image of everything that
// changes during a run (grains, elements, walls, cell, contact histories, energy ledger, engine
// internals), so a resumed run continues bit for bit. Layout: magic "CLUMP2DS", format version,
// then tagged sections; a trailing FNV-1a checksum catches truncated files.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace clump2d {

struct Scene;

class StateWriter {
 public:
  void u64(std::uint64_t v);
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v);
  void str(const std::string& s);
  void f64s(const std::vector<double>& v);
  void i32s(const std::vector<int>& v);
  void u8s(const std::vector<std::uint8_t>& v);
  void bytes(const void* data, std::size_t n);
  const std::string& buffer() const { return buf_; }

 private:
  std::string buf_;
};

class StateReader {
 public:
  StateReader(std::string data, std::string origin) : buf_(std::move(data)), origin_(std::move(origin)) {}
  std::uint64_t u64();
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64();
  std::string str();
  std::vector<double> f64s();
  std::vector<int> i32s();
  std::vector<std::uint8_t> u8s();
  void bytes(void* data, std::size_t n);
  const std::string& origin() const { return origin_; }

 private:
  std::string buf_;
  std::string origin_;
  std::size_t pos_ = 0;
};

// Full state including engine internals (checkpoints, --resume).
void save_state_file(const Scene& scene, const std::filesystem::path& path);
// Loads into a scene built from the same scene file. with_engines=false loads only the mechanical
// state (grains, elements, walls, cell, contacts) to start another scene from it (--from).
void load_state_file(Scene& scene, const std::filesystem::path& path, bool with_engines);

// Writes `content` to `path` through a temporary file in the same directory and a rename, so a
// reader never sees half a file.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

}  // namespace clump2d
