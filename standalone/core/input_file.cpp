#include "core/input_file.hpp"

#include <cctype>
#include <fstream>
#include <sstream>

#include "core/input_error.hpp"

namespace clump2d {

namespace {

std::string bytes_text(std::uintmax_t n) {
  std::ostringstream o;
  o.precision(3);
  if (n >= (std::uintmax_t{1} << 30)) o << static_cast<double>(n) / static_cast<double>(std::uintmax_t{1} << 30) << " GiB";
  else if (n >= (std::uintmax_t{1} << 20)) o << static_cast<double>(n) / static_cast<double>(std::uintmax_t{1} << 20) << " MiB";
  else o << n << " bytes";
  return o.str();
}

const char* kind_of(const std::filesystem::file_status& st) {
  switch (st.type()) {
    case std::filesystem::file_type::directory: return "a directory";
    case std::filesystem::file_type::character: return "a character device";
    case std::filesystem::file_type::block: return "a block device";
    case std::filesystem::file_type::fifo: return "a named pipe";
    case std::filesystem::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

}  // namespace

std::uintmax_t check_input_file(const std::filesystem::path& path, const std::string& what, std::uintmax_t max_bytes,
                                const std::string& referrer, const std::string& key) {
  auto fail = [&](const std::string& reason) -> InputError {
    if (key.empty()) return InputError(path.string(), "", what + " " + reason);
    return InputError(referrer, key, what + " '" + path.string() + "' " + reason);
  };
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);  // follows symbolic links
  // A symbolic-link loop or a path through a file is not "missing": say what it is.
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
    throw fail("cannot be reached (" + ec.message() + ")");
  if (ec || !std::filesystem::exists(st)) throw fail("does not exist");
  if (!std::filesystem::is_regular_file(st))
    throw fail(std::string("is ") + kind_of(st) + ", not a regular file: refused before reading");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw fail("cannot be read (" + ec.message() + ")");
  if (size > max_bytes)
    throw fail("is " + bytes_text(size) + ", above its limit of " + bytes_text(max_bytes));
  return size;
}

std::string read_input_file(const std::filesystem::path& path, const std::string& what, std::uintmax_t max_bytes,
                            const std::string& referrer, const std::string& key) {
  const std::uintmax_t size = check_input_file(path, what, max_bytes, referrer, key);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (key.empty()) throw InputError(path.string(), "", "cannot open " + what + " (unreadable)");
    throw InputError(referrer, key, "cannot open " + what + " '" + path.string() + "' (unreadable)");
  }
  // One byte more than the size seen, so a file that changes meanwhile (or a /proc file, whose
  // size reads 0) is noticed instead of followed.
  std::string data(static_cast<std::size_t>(size) + 1, '\0');
  in.read(data.data(), static_cast<std::streamsize>(data.size()));
  const std::size_t got = static_cast<std::size_t>(in.gcount());
  if (got != size) {
    if (key.empty()) throw InputError(path.string(), "", what + " changed size while being read");
    throw InputError(referrer, key, what + " '" + path.string() + "' changed size while being read");
  }
  data.resize(got);
  return data;
}

void check_toml_key_depth(const std::string& text, const std::string& origin) {
  int parts = 1;       // dot-separated parts of the key (or dotted value) being scanned
  char quote = 0;      // inside a '...' or "..." string: its dots are not key separators
  long long line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      quote = 0;  // a key never spans lines (multi-line strings hold values, whose dots only over-count)
      parts = 1;
      continue;
    }
    if (quote) {
      if (c == '\\' && quote == '"') ++i;  // an escaped character, e.g. \"
      else if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '.') {
      if (++parts > kMaxTomlKeyParts)
        throw InputError(origin, "", "line " + std::to_string(line) + ": a dotted key of more than " +
                                         std::to_string(kMaxTomlKeyParts) +
                                         " parts (the TOML reader builds it recursively; a scene's keys have 3)");
    } else if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == ' ' || c == '\t')) {
      parts = 1;  // '=', '[', ',', '{' ... end the key
    }
  }
}

}  // namespace clump2d
