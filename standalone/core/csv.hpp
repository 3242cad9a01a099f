// The CSV dialect clump2d writes and reads (series.csv, assembly and grain-type files, curve files
// of other engines): comma-separated fields, no quoting (no field contains a comma), CR of CRLF
// line ends ignored.
#pragma once

#include <string>
#include <vector>

namespace clump2d {

// Fields of one line, in order; an empty line gives one empty field.
std::vector<std::string> split_csv_line(const std::string& line);

}  // namespace clump2d
