#include "core/output_target.hpp"

#include <sys/stat.h>

#include <cerrno>

#include "core/input_error.hpp"

namespace clump2d {

std::string output_target_refusal(const std::filesystem::path& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return "";  // absent (or unreachable: the write itself will say so)
  if (S_ISREG(st.st_mode)) return "";
  if (S_ISLNK(st.st_mode)) return "is a symbolic link";
  if (S_ISCHR(st.st_mode)) return "is a character device";
  if (S_ISBLK(st.st_mode)) return "is a block device";
  if (S_ISFIFO(st.st_mode)) return "is a named pipe";
  if (S_ISSOCK(st.st_mode)) return "is a socket";
  if (S_ISDIR(st.st_mode)) return "is a directory";
  return "is not a regular file";
}

void check_output_target(const std::filesystem::path& path, const std::string& referrer, const std::string& key) {
  const std::string why = output_target_refusal(path);
  if (why.empty()) return;
  throw InputError(referrer.empty() ? path.string() : referrer, key,
                   "output '" + path.string() + "' " + why +
                       ": an output replaces only a regular file (remove it or name another path); nothing written");
}

}  // namespace clump2d
