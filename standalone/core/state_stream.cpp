// The byte streams of the state file (StateWriter, StateReader: little-endian raw values, length-
// prefixed strings and arrays, reads checked against the end) and the atomic file write every output uses
// (which replaces only a regular file: core/output_target.hpp).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

#include "core/input_error.hpp"
#include "core/output_target.hpp"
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

namespace {

// Creates the temporary file itself (O_EXCL | O_NOFOLLOW): a name planted beforehand, a link to a
// device say, is never opened and written through. A regular file of that name is a temporary of
// an earlier process of the same pid that was killed: it is removed and the create retried.
int create_temporary(const std::filesystem::path& tmp) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0 || errno != EEXIST || !output_target_refusal(tmp).empty()) return fd;
    ::unlink(tmp.c_str());
  }
  return -1;
}

}  // namespace

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  // Refused before the temporary file exists, and again just before the rename below (the last
  // line of defence: whatever the caller checked, a device is never renamed over).
  auto refuse = [&](const std::string& why) {
    throw OutputError("refused to write " + path.string() + ": it " + why + ", and an output replaces only a regular file");
  };
  if (const std::string why = output_target_refusal(path); !why.empty()) refuse(why);
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());  // as the shapes callers expect
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  auto fail = [&](const std::string& what, int err) {
    std::error_code ec;
    if (output_target_refusal(tmp).empty()) std::filesystem::remove(tmp, ec);
    throw OutputError("cannot write " + path.string() + ": " + what + (err ? std::string(" (") + std::strerror(err) + ")" : ""));
  };
  const int fd = create_temporary(tmp);
  if (fd < 0) {
    const int err = errno;
    const std::string why = output_target_refusal(tmp);
    throw OutputError("cannot write " + path.string() + ": cannot create " + tmp.string() +
                      (why.empty() ? "" : " (it " + why + ")") + (err ? std::string(" (") + std::strerror(err) + ")" : ""));
  }
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : 0;
      ::close(fd);
      fail("short write", err);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) fail("close failed", errno);
  if (const std::string why = output_target_refusal(path); !why.empty()) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    refuse(why);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw OutputError("cannot write " + path.string() + ": rename failed (" + ec.message() + ")");
  }
}

}  // namespace clump2d
