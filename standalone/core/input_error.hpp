// The one error type for bad input: every message names the file, the key and the reason, so a
// user can fix a scene without reading our source. The CLI prints what() on one line and exits 2.
#pragma once

#include <stdexcept>
#include <string>

namespace clump2d {

class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string key, std::string reason)
      : std::runtime_error(format(file, key, reason)),
        file_(std::move(file)),
        key_(std::move(key)),
        reason_(std::move(reason)) {}

  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  static std::string format(const std::string& file, const std::string& key, const std::string& reason) {
    std::string out = file.empty() ? std::string("<input>") : file;
    if (!key.empty()) out += ": key '" + key + "'";
    out += ": " + reason;
    return out;
  }
  std::string file_, key_, reason_;
};

}  // namespace clump2d
