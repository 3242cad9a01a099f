// The one rule every writer follows: an output replaces only a regular file. Outputs are written
// to a temporary file and renamed over their target, and a rename replaces whatever the name
// was: a device node (as root, `save = "/dev/null"` replaced the host's /dev/null with a regular
// file), a named pipe, a socket, or a symbolic link (the link itself, not the file it points at,
// so what the user meant to update is left stale). So a target that exists and is not a regular
// file (lstat: the link is not followed) is refused. docs/exit-codes.md states the rule.
#pragma once

#include <filesystem>
#include <string>

namespace clump2d {

// "" when `path` may be written (it does not exist, or it is a regular file that is not a
// symbolic link), else why not ("is a symbolic link", "is a character device", ...).
std::string output_target_refusal(const std::filesystem::path& path);

// Refuses up front (InputError) an output path that may not be written: the error names
// `referrer` (the scene; "": the path itself) and `key` (a scene key or a command-line
// option) and quotes the path, before anything is computed or written.
void check_output_target(const std::filesystem::path& path, const std::string& referrer, const std::string& key);

}  // namespace clump2d
