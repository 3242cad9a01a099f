// SHA-256 of a byte string, hex encoded: the case-file hash recorded in summary.json and checked
// when a run resumes from a checkpoint (FIPS 180-4).
#pragma once

#include <string>

namespace clump2d {
std::string sha256_hex(const std::string& data);
}
