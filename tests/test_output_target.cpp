// The last line of defence of every writer (core/state_stream.cpp write_file_atomic): a target
// that exists and is not a regular file is never renamed over, and a planted temporary name is
// never written through; and the .pvd collections (core/pvd_file.cpp): appends equal the whole
// text byte for byte, a read is strict about numbers and tolerant of a torn last append. Device
// nodes, pipes and links are made in a temporary directory only (never the machine's /dev).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/input_error.hpp"
#include "core/output_target.hpp"
#include "core/state_io.hpp"
#include "core/vtp_file.hpp"

namespace clump2d {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("clump2d_outputs_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

struct NodeId {
  mode_t type = 0;
  dev_t rdev = 0;
  ino_t ino = 0;
  bool operator==(const NodeId&) const = default;
};
NodeId node_id(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::lstat(p.c_str(), &st), 0) << p;
  return {static_cast<mode_t>(st.st_mode & S_IFMT), st.st_rdev, st.st_ino};
}

TEST(OutputTarget, WriteFileAtomicNeverReplacesANodeThatIsNotARegularFile) {
  const fs::path d = temp_dir("atomic");
  std::vector<std::pair<fs::path, std::string>> nodes;
  if (::mknod((d / "null").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) nodes.push_back({d / "null", "character device"});
  if (::mknod((d / "full").c_str(), S_IFCHR | 0666, makedev(1, 7)) == 0) nodes.push_back({d / "full", "character device"});
  ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0600), 0);
  nodes.push_back({d / "fifo", "named pipe"});
  std::ofstream(d / "file") << "the user's file\n";
  fs::create_symlink(d / "file", d / "link_to_file");
  nodes.push_back({d / "link_to_file", "symbolic link"});
  fs::create_symlink(d / "null", d / "link_to_device");
  nodes.push_back({d / "link_to_device", "symbolic link"});
  fs::create_directories(d / "dir");
  nodes.push_back({d / "dir", "directory"});
  for (const auto& [node, kind] : nodes) {
    SCOPED_TRACE(node.string());
    const NodeId before = node_id(node);
    try {
      write_file_atomic(node, "clobber\n");
      ADD_FAILURE() << "written";
    } catch (const OutputError& e) {
      EXPECT_NE(std::string(e.what()).find(kind), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("replaces only a regular file"), std::string::npos) << e.what();
    }
    EXPECT_EQ(node_id(node), before) << "the node was replaced";
    EXPECT_THROW(check_output_target(node, "scene.toml", "assembly.save"), InputError);
  }
  EXPECT_EQ(slurp(d / "file"), "the user's file\n");
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "temporary left: " << e.path();
  // The positive control: a regular file is replaced, and an absent one created.
  write_file_atomic(d / "file", "new\n");
  write_file_atomic(d / "new", "new\n");
  EXPECT_EQ(slurp(d / "file"), "new\n");
  EXPECT_EQ(slurp(d / "new"), "new\n");
  fs::remove_all(d);
}

TEST(OutputTarget, APlantedTemporaryNameIsNeverWrittenThrough) {
  const fs::path d = temp_dir("planted");
  std::ofstream(d / "victim") << "untouched\n";
  const fs::path tmp = d / ("out.txt.tmp." + std::to_string(::getpid()));
  fs::create_symlink(d / "victim", tmp);
  EXPECT_THROW(write_file_atomic(d / "out.txt", "payload\n"), OutputError);
  EXPECT_EQ(slurp(d / "victim"), "untouched\n");
  EXPECT_TRUE(fs::is_symlink(tmp));
  // A stale regular temporary of this pid (a killed earlier process) is replaced.
  fs::remove(tmp);
  std::ofstream(tmp) << "stale";
  write_file_atomic(d / "out.txt", "payload\n");
  EXPECT_EQ(slurp(d / "out.txt"), "payload\n");
  EXPECT_FALSE(fs::exists(tmp));
  fs::remove_all(d);
}

TEST(PvdFile, AppendsEqualTheWholeCollection) {
  const fs::path d = temp_dir("pvd");
  const fs::path pvd = d / "c.pvd";
  std::vector<PvdEntry> entries;
  std::uintmax_t bytes = 0;
  for (int k = 0; k < 50; ++k) {
    entries.push_back({1e-7 * k + 1e-23, "vtk/x_" + std::to_string(k) + ".vtp"});
    bytes = append_pvd_entry(pvd, bytes, entries.back(), entries);
    ASSERT_EQ(slurp(pvd), pvd_text(entries)) << "after " << k + 1 << " entries";
    ASSERT_EQ(bytes, fs::file_size(pvd));
  }
  const std::vector<PvdEntry> back = read_pvd(pvd);
  ASSERT_EQ(back.size(), entries.size());
  for (std::size_t k = 0; k < back.size(); ++k) EXPECT_EQ(back[k].time, entries[k].time);
  // A file changed behind the writer's back is rewritten whole, not patched at a wrong offset.
  std::ofstream(pvd, std::ios::app) << "<!-- x -->\n";
  entries.push_back({1.0, "vtk/x_last.vtp"});
  bytes = append_pvd_entry(pvd, bytes, entries.back(), entries);
  EXPECT_EQ(slurp(pvd), pvd_text(entries));
  fs::remove_all(d);
}

TEST(PvdFile, ReadRefusesMalformedNumbersAndDropsATornLastAppend) {
  const fs::path d = temp_dir("pvd_read");
  const std::vector<PvdEntry> two = {{0.5, "vtk/a_1.vtp"}, {1.5, "vtk/a_2.vtp"}};
  const std::string good = pvd_text(two);
  auto refused = [&](const std::string& text, const std::string& fragment) {
    std::ofstream(d / "c.pvd", std::ios::trunc) << text;
    try {
      read_pvd(d / "c.pvd");
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  for (const char* bad : {"1e999", "nan", "-inf", "0.5x", ""}) {
    std::string text = good;
    text.replace(text.find("\"0.5\""), 5, std::string("\"") + bad + "\"");
    refused(text, "is not a finite number");
  }
  std::string no_file = good;
  no_file.replace(no_file.find(" file="), 6, " fyle=");
  refused(no_file, "without its timestep or file");
  // A kill during an append leaves the last line cut short (and pieces of the old closing tags).
  std::string torn = good.substr(0, good.find("    <DataSet timestep=\"1.5\"")) + "    <DataSet timestep=\"2.5\" gro" + "ction>\n</VTKFile>\n";
  std::ofstream(d / "c.pvd", std::ios::trunc) << torn;
  EXPECT_EQ(read_pvd(d / "c.pvd").size(), 1u);
  ASSERT_EQ(::mkfifo((d / "fifo.pvd").c_str(), 0600), 0);
  EXPECT_THROW(read_pvd(d / "fifo.pvd"), InputError);
  fs::remove_all(d);
}

}  // namespace
}  // namespace clump2d
