// The .pvd collections of a VTK time series (core/vtp_file.hpp): appended one entry per frame, and
// read back by a resumed run.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "core/output_target.hpp"
#include "core/state_io.hpp"
#include "core/vtp_file.hpp"

namespace clump2d {

std::uintmax_t append_pvd_entry(const std::filesystem::path& path, std::uintmax_t bytes, const PvdEntry& e,
                                const std::vector<PvdEntry>& entries) {
  const std::uintmax_t tail = std::strlen(kPvdTail);
  auto rewrite = [&] {
    const std::string text = pvd_text(entries);
    write_file_atomic(path, text);
    return static_cast<std::uintmax_t>(text.size());
  };
  if (bytes < tail) return rewrite();
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return rewrite();
    throw OutputError("cannot write " + path.string() + ": " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || static_cast<std::uintmax_t>(st.st_size) != bytes) {
    ::close(fd);
    return rewrite();  // not the file this process wrote: write_file_atomic refuses a non-regular one
  }
  const std::string text = pvd_line(e) + kPvdTail;
  std::size_t done = 0;
  const off_t at = static_cast<off_t>(bytes - tail);
  while (done < text.size()) {
    const ssize_t n = ::pwrite(fd, text.data() + done, text.size() - done, at + static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw OutputError("cannot write " + path.string() + ": short write (" + std::strerror(err) + ")");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) throw OutputError("cannot write " + path.string() + ": close failed (" + std::strerror(errno) + ")");
  return bytes - tail + text.size();
}

namespace {

// The value of `key="..."` on a DataSet line; false when it is absent or unterminated.
bool attribute(const std::string& line, const std::string& key, std::string& value) {
  const std::string tag = " " + key + "=\"";
  const std::size_t at = line.find(tag);
  if (at == std::string::npos) return false;
  const std::size_t from = at + tag.size(), to = line.find('"', from);
  if (to == std::string::npos) return false;
  value = line.substr(from, to - from);
  return true;
}

}  // namespace

std::vector<PvdEntry> read_pvd(const std::filesystem::path& path) {
  std::vector<PvdEntry> out;
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return out;
  if (const std::string why = output_target_refusal(path); !why.empty())
    throw InputError(path.string(), "", "the VTK collection " + why + ", not a regular file");
  const std::string text = read_input_file(path, "VTK collection", kMaxTextBytes);
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::size_t last_dataset = lines.size();
  for (std::size_t k = 0; k < lines.size(); ++k)
    if (lines[k].find("<DataSet ") != std::string::npos) last_dataset = k;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const std::string& line = lines[k];
    if (line.find("<DataSet ") == std::string::npos) continue;
    const std::string where = "line " + std::to_string(k + 1) + ": ";
    std::string time, file;
    const bool whole = line.find("/>") != std::string::npos;
    if (!whole && k == last_dataset) break;  // the last append, cut short by a kill
    if (!whole || !attribute(line, "timestep", time) || !attribute(line, "file", file))
      throw InputError(path.string(), "", where + "a DataSet line without its timestep or file: " + line.substr(0, 200));
    // strtod over the whole value, and finite: std::stod threw out_of_range (an exit 1) on 1e999.
    char* end = nullptr;
    const double t = std::strtod(time.c_str(), &end);
    if (time.empty() || end != time.c_str() + time.size() || !std::isfinite(t))
      throw InputError(path.string(), "timestep", where + "'" + time.substr(0, 40) + "' is not a finite number");
    out.push_back({t, file});
  }
  return out;
}

}  // namespace clump2d
