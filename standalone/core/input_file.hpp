// The one way the readers open an input file, and the size limits they accept. A path that is not
// a regular file (a directory, /dev/zero, a pipe, a socket) is refused before it is opened: opening
// a pipe blocks, and reading /dev/zero never ends. A file over its limit is refused from its size
// alone, before a byte is read, so that a wrong path fails in milliseconds instead of after
// minutes and gigabytes. docs/exit-codes.md lists the limits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace clump2d {

// Scene files (TOML). toml++ needs ~20 bytes of memory per byte of text and parses ~5 MB/s with
// [[grain]] tables (measured: 23 MB, 500k one-element grains, 6.7 s and 500 MB), so 16 MiB (~350k
// grains, ~4 s) is the largest scene worth writing as text; larger assemblies belong in an
// [assembly] file, which is read line by line.
constexpr std::uintmax_t kMaxSceneBytes = std::uintmax_t{16} << 20;
// Outline files: the library's outlines are ~3 kB; 4 MiB holds ~200k vertices, twice
// kMaxOutlineVertices in the densest format.
constexpr std::uintmax_t kMaxOutlineBytes = std::uintmax_t{4} << 20;
// Saved assemblies (grains CSV, types CSV): ~150 bytes per grain, so 1 GiB holds the generator's
// largest count (2e6 grains) three times over.
constexpr std::uintmax_t kMaxAssemblyBytes = std::uintmax_t{1} << 30;
// Tolerance files of `clump2d compare`, series.csv and summary.json of a run directory.
constexpr std::uintmax_t kMaxTextBytes = std::uintmax_t{1} << 30;
// State files: 4 GiB, about 30 million elements with their contacts.
constexpr std::uintmax_t kMaxStateBytes = std::uintmax_t{4} << 30;

// Elements (circles) of one grain. The finest decompositions have ~40 (docs/accuracy.md, fidelity
// 0.0025), the decomposition's own budget bound is 1000. The exact disc-union mass properties
// cost O(n) when circles overlap only their neighbours, but O(n^2) when all overlap one another
// (measured: 10000 such circles 12 s), so 2000 keeps that worst case near 0.5 s.
constexpr std::size_t kMaxElementsPerGrain = 2000;
// Elements of a whole scene: ~250 bytes each with their contacts, so 2e7 is ~5 GB, four times the
// largest benchmark (256k grains, ~5e6 elements).
constexpr std::size_t kMaxElements = 20000000;
// Vertices of one outline: the library's have ~100; the outline checks (Boost.Geometry
// self-intersection) and the decomposition's distance queries grow faster than linearly.
constexpr std::size_t kMaxOutlineVertices = 100000;
// |x|, |y| of element centres and wall points, m. At 1e6 m a double's spacing is 1.2e-10 m, still
// 1e-8 of a 1 cm radius; much further out the rounding of world positions eats into contact
// overlaps and a clump's element offsets vanish (at 1e300 every element sits on the centroid).
constexpr double kMaxCoordinate = 1e6;

// Refuses (InputError) a path that does not exist, is not a regular file (symbolic links are
// followed) or is larger than max_bytes. `what` names the file's role ("scene file"). With `key`
// non-empty the error names `referrer` (the scene that refers to the file) and that key, and
// quotes the path in the reason; otherwise it names the path itself. Returns the size in bytes.
std::uintmax_t check_input_file(const std::filesystem::path& path, const std::string& what, std::uintmax_t max_bytes,
                                const std::string& referrer = "", const std::string& key = "");

// A dotted key of more parts than this (a.b.c... = 1, [a.b.c...]) is refused before toml++
// parses the text: toml++ builds a dotted key's tables recursively, and a key of 1e5 parts
// overflows the stack (a segfault). toml++ limits inline nesting to 256 itself; a scene needs 3.
constexpr int kMaxTomlKeyParts = 256;
// Refuses (InputError naming `origin` and the line) TOML text with a run of more than
// kMaxTomlKeyParts dot-separated bare or quoted key parts; dots inside strings do not count.
void check_toml_key_depth(const std::string& text, const std::string& origin);

// check_input_file, then the whole content (refused if the file grew past max_bytes meanwhile).
std::string read_input_file(const std::filesystem::path& path, const std::string& what, std::uintmax_t max_bytes,
                            const std::string& referrer = "", const std::string& key = "");

}  // namespace clump2d
