// The byte streams of the state file (StateWriter, StateReader: little-endian raw values, length-
// prefixed strings and arrays, reads checked against the end) and the atomic file write every output uses.
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>

#include "core/input_error.hpp"
#include "core/state_io.hpp"

namespace clump2d {

void StateWriter::bytes(const void* data, std::size_t n) { buf_.append(static_cast<const char*>(data), n); }
void StateWriter::u64(std::uint64_t v) { bytes(&v, sizeof v); }
void StateWriter::f64(double v) { bytes(&v, sizeof v); }
void StateWriter::str(const std::string& s) {
  u64(s.size());
  bytes(s.data(), s.size());
}
void StateWriter::f64s(const std::vector<double>& v) {
  u64(v.size());
  bytes(v.data(), v.size() * sizeof(double));
}
void StateWriter::i32s(const std::vector<int>& v) {
  u64(v.size());
  bytes(v.data(), v.size() * sizeof(int));
}
void StateWriter::u8s(const std::vector<std::uint8_t>& v) {
  u64(v.size());
  bytes(v.data(), v.size());
}

void StateReader::bytes(void* data, std::size_t n) {
  if (pos_ + n > buf_.size()) throw InputError(origin_, "", "state file is truncated or corrupt");
  std::memcpy(data, buf_.data() + pos_, n);
  pos_ += n;
}
std::uint64_t StateReader::u64() {
  std::uint64_t v;
  bytes(&v, sizeof v);
  return v;
}
double StateReader::f64() {
  double v;
  bytes(&v, sizeof v);
  return v;
}
void require_finite(double v, const std::string& name, const std::string& origin) {
  if (!std::isfinite(v)) throw InputError(origin, "", "state file field " + name + " is not finite");
}
void require_finite(const std::vector<double>& v, const std::string& name, const std::string& origin) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) throw InputError(origin, "", "state file field " + name + "[" + std::to_string(i) + "] is not finite");
}
double StateReader::finite_f64(const std::string& name) {
  const double v = f64();
  require_finite(v, name, origin_);
  return v;
}
std::vector<double> StateReader::finite_f64s(const std::string& name) {
  std::vector<double> v = f64s();
  require_finite(v, name, origin_);
  return v;
}
std::int64_t StateReader::i64_in(std::int64_t lo, std::int64_t hi, const std::string& name) {
  const std::int64_t v = i64();
  if (v < lo || v > hi)
    throw InputError(origin_, "", std::string("state file field ") + name + " = " + std::to_string(v) + " is outside [" +
                                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}
std::string StateReader::str() {
  const std::uint64_t n = u64();
  if (n > buf_.size()) throw InputError(origin_, "", "state file is corrupt (string length)");
  std::string s(n, '\0');
  bytes(s.data(), n);
  return s;
}
std::vector<double> StateReader::f64s() {
  const std::uint64_t n = u64();
  if (n > buf_.size()) throw InputError(origin_, "", "state file is corrupt (array length)");
  std::vector<double> v(n);
  bytes(v.data(), n * sizeof(double));
  return v;
}
std::vector<int> StateReader::i32s() {
  const std::uint64_t n = u64();
  if (n > buf_.size()) throw InputError(origin_, "", "state file is corrupt (array length)");
  std::vector<int> v(n);
  bytes(v.data(), n * sizeof(int));
  return v;
}
std::vector<std::uint8_t> StateReader::u8s() {
  const std::uint64_t n = u64();
  if (n > buf_.size()) throw InputError(origin_, "", "state file is corrupt (array length)");
  std::vector<std::uint8_t> v(n);
  bytes(v.data(), n);
  return v;
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());  // as the shapes callers expect
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  auto fail = [&](const std::string& what) {
    const int err = errno;
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw OutputError("cannot write " + path.string() + ": " + what + (err ? std::string(" (") + std::strerror(err) + ")" : ""));
  };
  {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail("cannot create " + tmp.string());
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) fail("short write");
    out.close();
    if (!out) fail("close failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw OutputError("cannot write " + path.string() + ": rename failed (" + ec.message() + ")");
  }
}

}  // namespace clump2d
