// The engine's own restartable state format: a little-endian binary image of everything that
// changes during a run (grains, elements, walls, cell, contact histories, energy ledger, engine
// internals), so a resumed run continues bit for bit. Layout: magic "CLUMP2DS", format version,
// then tagged sections; a trailing FNV-1a checksum catches truncated files.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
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

// The refusal of a non-finite field, "state file field NAME[i] is not finite" (InputError from
// `origin`): shared by StateReader's checked reads and load_state_file's field checks.
void require_finite(double v, const std::string& name, const std::string& origin);
void require_finite(const std::vector<double>& v, const std::string& name, const std::string& origin);

class StateReader {
 public:
  StateReader(std::string data, std::string origin) : buf_(std::move(data)), origin_(std::move(origin)) {}
  std::uint64_t u64();
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64();
  // Fields that feed the step or the validity verdict: a state whose checksum is right can still
  // hold a NaN that was saved, or a hand-edited value. These throw InputError naming the field.
  double finite_f64(const std::string& name);
  std::vector<double> finite_f64s(const std::string& name);
  std::int64_t i64_in(std::int64_t lo, std::int64_t hi, const std::string& name);
  std::string str();
  std::vector<double> f64s();
  std::vector<int> i32s();
  std::vector<std::uint8_t> u8s();
  void bytes(void* data, std::size_t n);
  const std::string& origin() const { return origin_; }
  std::string rest() const { return pos_ < buf_.size() ? buf_.substr(pos_) : std::string(); }  // the unread bytes

 private:
  std::string buf_;
  std::string origin_;
  std::size_t pos_ = 0;
};

// Full state including engine internals (checkpoints, stage ends); `runner` is the runner's own
// section (the series rows of a checkpoint), stored as is.
void save_state_file(const Scene& scene, const std::filesystem::path& path, const std::string& runner = "");

// How a state file is used.
enum class StateUse {
  mechanics,  // grains, elements, walls, cell, contacts only (export, tests, the Python module)
  // --from: the mechanics and the clock (step, time), the energy ledger restarted; every engine
  // that continues_from_state() and has the type and parameters of the engine at the same place
  // in the file gets its state back (before its setup): an unchanged scene continues bit for bit.
  continue_run,
  resume,  // --resume: everything, for the scene file that wrote it (its hash must match)
};

struct StateLoadReport {
  std::string runner;                  // the runner's section ("" if none)
  std::vector<std::string> restored;   // engines whose state was restored
  std::vector<std::string> fresh;      // engines that start fresh (continue_run: mismatch or a controller)
  std::vector<std::string> history_zeroed;   // contact history the scene keeps and the file lacks (zero)
  std::vector<std::string> history_dropped;  // contact history in the file that no listed engine keeps
  std::uint64_t version = 0;
};

// Loads into a scene built from a scene file, before setup_engines. Refuses (InputError naming the
// file) a non-regular file, a file over 4 GiB, a bad magic, version or checksum, and fields that are
// not sane: non-finite or negative where they cannot be, counts that do not match, indices out of
// range. StateUse::resume also refuses a state of another scene file or engine list.
StateLoadReport load_state_file(Scene& scene, const std::filesystem::path& path, StateUse use);
// The former interface: with_engines = true is StateUse::resume, false StateUse::mechanics.
inline void load_state_file(Scene& scene, const std::filesystem::path& path, bool with_engines) {
  load_state_file(scene, path, with_engines ? StateUse::resume : StateUse::mechanics);
}

// The state format version this build writes (a file of another version is refused).
std::uint64_t state_format_version();

// Writes `content` to `path` through a temporary file in the same directory and a rename, so a
// reader never sees half a file. Every write is checked: a full disk or a file-size limit throws
// OutputError (the temporary file removed) instead of leaving a short file behind. A target that
// exists and is not a regular file (a device, pipe, socket, directory, symbolic link) is never
// renamed over: OutputError (core/output_target.hpp; callers refuse such paths up front).
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

// A failed write of a result file (disk full, file-size limit, permissions): the runner exits 5.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace clump2d
