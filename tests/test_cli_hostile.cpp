// The hostile-input corpus, part 1 (label cli): inputs a DEM user can feed by mistake, each run
// through the real `clump2d` binary under a time limit with its expected exit code and a fragment
// of its message. Exit-2 cases must also be fast (< 2 s) and create no output directory.
//  - StaticCorpus: every cases/tests/hostile/*.toml; its header says what to expect
//    ("# exit:", "# key:", "# reason:", "# command:", see cases/tests/hostile/README.md).
//  - MadeCases, files made here in a temporary directory: directories, pipes, oversized and
//    malformed files, assemblies whose `save` must not be written, other subcommands.
//  - MadeDeviceCases: input paths given a zero device made in the case's own temporary
//    directory (mknod c 1 5), never the host's device; skipped where mknod is refused.
// Part 2 (tests/test_cli_hostile_state.cpp) patches state files and misuses --from / --resume.
#include "cli_hostile_util.hpp"

#include <sys/stat.h>

#include <cmath>
#include <functional>
#include <map>

namespace {

using namespace hostile;

struct Header {
  Expect expect;
  std::string command = "run {scene} --out {out}";
  std::string how;
};

Header read_header(const fs::path& file) {
  Header h;
  std::istringstream in(slurp(file));
  for (std::string line; std::getline(in, line) && line.rfind("#", 0) == 0;) {
    auto field = [&](const char* name, std::string& to) {
      const std::string tag = std::string("# ") + name + ": ";
      if (line.rfind(tag, 0) == 0) to = line.substr(tag.size());
    };
    std::string code;
    field("exit", code);
    if (!code.empty()) h.expect.code = std::stoi(code);
    field("key", h.expect.key);
    field("reason", h.expect.reason);
    field("command", h.command);
    field("Hostile input", h.how);
  }
  return h;
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t k = s.find(from); k != std::string::npos; k = s.find(from, k + to.size())) s.replace(k, from.size(), to);
  return s;
}

TEST(CliHostile, StaticCorpus) {
  ASSERT_TRUE(fs::exists(binary())) << "build the clump2d target first: " << binary();
  const fs::path work = scratch("static");
  fs::remove_all(work);
  Log log;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kCorpus))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    const std::string name = f.stem().string();
    Header h = read_header(f);
    ASSERT_FALSE(h.expect.reason.empty()) << f << " has no '# reason:' line";
    h.expect.out = work / name / "out";
    std::string args = replaced(h.command, "{scene}", quoted(f));
    args = replaced(args, "{out}", quoted(h.expect.out));
    args = replaced(args, "{dir}", kCorpus.string());
    const Result r = run_clump2d(args, work / name);
    log.add(name, h.how, r);
    check(name, r, h.expect);
  }
  log.summary("static corpus");
  EXPECT_GE(files.size(), 60u);
  fs::remove_all(work);
}

// A case made here: `make` writes its files into `dir` and returns the command line after the
// binary; `after` checks what must (not) exist afterwards.
struct Made {
  std::string name, how;
  std::function<std::string(const fs::path& dir)> make;
  Expect expect;
  std::function<void(const fs::path& dir)> after = {};
};

std::string scene_file(const fs::path& dir, const std::string& text) {
  write_file(dir / "scene.toml", text);
  return quoted(dir / "scene.toml");
}

std::string elements(int n) {
  std::ostringstream o;
  o << "[[grain]]\nelements = [";
  for (int i = 0; i < n; ++i) o << (i ? ", " : "") << "[" << 0.0005 * i << ", " << 0.0003 * (i % 7) << ", 0.001]";
  o << "]\n";
  return o.str();
}

const char* kGrainsHeader = "# cell_x_m=0.1 cell_y_m=0.1 boundary=periodic series=disc\n"
                            "grain,type,shape,series,x_m,y_m,angle_rad,scale,d_eq_m\n0,0,g01,disc,0.05,0.05,0,1,0.01\n";
const char* kTypesHeader = "type,name,shape,series,outline_file,fidelity,min_radius,max_circles,scale,circle,x_m,y_m,r_m\n";
const std::string kAssemblyEngines =
    "[cell]\nperiodic = true\n[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = 1e7\n"
    "ks = 1e7\nmu = 0.5\n[[engine]]\ntype = \"leapfrog\"\n[[engine]]\ntype = \"critical_timestep\"\n";

std::string run(const std::string& scene_args) { return "run " + scene_args; }

std::string asm_scene(const fs::path& d, const std::string& body) {
  return scene_file(d, "[scene]\nsteps = 10\n[assembly]\n" + body + kAssemblyEngines);
}

// A finished run directory holding a two-row series (compare refuses a run without summary.json).
fs::path finished_run(const fs::path& d, const std::string& name) {
  write_file(d / name / "series.csv", "step,stage,eps_a,eps_v,sin_phi\n0,shear,0,0,0\n1,shear,0.01,0,0.1\n");
  write_file(d / name / "summary.json", "{\"valid\": true}\n");
  return d / name;
}

// The scene path.
void add_scene_cases(std::vector<Made>& c) {
  c.push_back({"scene_directory", "scene = a directory", [=](const fs::path& d) { return run(quoted(d) + " --out " + quoted(d / "out")); },
               {2, "", "is a directory, not a regular file"}});
  c.push_back({"scene_fifo", "scene = a named pipe (opening it blocked forever)",
               [=](const fs::path& d) {
                 ::mkfifo((d / "scene.toml").c_str(), 0600);
                 return run(quoted(d / "scene.toml") + " --out " + quoted(d / "out"));
               },
               {2, "", "a named pipe"}});
  c.push_back({"scene_17MiB", "a 17 MiB scene file (sparse: NUL bytes)",
               [=](const fs::path& d) {
                 std::ofstream(d / "scene.toml") << "";
                 fs::resize_file(d / "scene.toml", std::uintmax_t{17} << 20);
                 return run(quoted(d / "scene.toml") + " --out " + quoted(d / "out"));
               },
               {2, "", "above its limit of 16 MiB"}});
  // A dotted key 1e5 parts deep segfaulted inside toml++ (its tables are built recursively).
  for (const char* form : {"key", "header"})
    c.push_back({std::string("scene_dotted_") + form + "_1e5_deep", std::string("a dotted ") + form + " of 1e5 parts (segfaulted)",
                 [=](const fs::path& d) {
                   std::string deep;
                   for (int i = 0; i < 100000; ++i) deep += "x.";
                   std::ofstream(d / "scene.toml") << "[scene]\nsteps = 10\n"
                                                   << (std::string(form) == "key" ? deep + "y = 1\n" : "[" + deep + "y]\n");
                   return run(quoted(d / "scene.toml") + " --dry-run");
                 },
                 {2, "", "a dotted key of more than 256 parts"}});
  c.push_back({"scene_missing", "a scene path that does not exist",
               [=](const fs::path& d) { return run(quoted(d / "nope.toml") + " --out " + quoted(d / "out")); }, {2, "", "does not exist"}});
  c.push_back({"scene_empty", "an empty scene file",
               [=](const fs::path& d) { return run(scene_file(d, "") + " --out " + quoted(d / "out")); }, {2, "scene", "missing [scene]"}});
  c.push_back({"scene_nul_bytes", "a scene with NUL bytes in a key",
               [=](const fs::path& d) { return run(scene_file(d, std::string("[scene]\nst\0eps = 1\n", 19)) + " --out " + quoted(d / "out")); },
               {2, "", "TOML syntax error"}});
  c.push_back({"scene_binary", "a binary file as scene (the binary itself)",
               [=](const fs::path& d) { return run(quoted(binary()) + " --out " + quoted(d / "out")); }, {2, "", "TOML syntax error"}});
  c.push_back({"scene_deep_nesting", "an array nested 100000 deep (a recursive parser's stack)",
               [=](const fs::path& d) {
                 return run(scene_file(d, "a = " + std::string(100000, '[') + std::string(100000, ']') + "\n") + " --out " + quoted(d / "out"));
               },
               {2, "", "TOML syntax error"}});
  c.push_back({"grain_2001_elements", "one grain of 2001 elements, above the per-grain limit",
               [=](const fs::path& d) {
                 return run(scene_file(d, "[scene]\nsteps = 10\ndt = 1e-7\n" + elements(2001) + kEngines) + " --out " +
                            quoted(d / "out"));
               },
               {2, "grain[0].elements", "above the limit of 2000"}});
  c.push_back({"grain_1e6_elements", "one grain of 1e6 elements (30 MB; reading was O(n^2): hung)",
               [=](const fs::path& d) {
                 return run(scene_file(d, "[scene]\nsteps = 10\ndt = 1e-7\n" + elements(1000000) + kEngines) + " --out " + quoted(d / "out"));
               },
               {2, "", "above its limit of 16 MiB"}});
  c.push_back({"out_is_a_file", "--out names an existing regular file",
               [=](const fs::path& d) {
                 write_file(d / "out", "not a directory\n");
                 return run(scene_file(d, two_discs()) + " --out " + quoted(d / "out"));
               },
               {2, "--out", "exists and is not a directory"},
               [](const fs::path& d) { EXPECT_EQ(slurp(d / "out"), "not a directory\n") << "--out file touched"; }});
  c.push_back({"run_without_scene", "`clump2d run` with no scene (CLI11's 106 before)", [=](const fs::path&) { return std::string("run"); },
               {2, "", "scene is required"}});
}

// Outlines and assembly files.
void add_input_file_cases(std::vector<Made>& c) {
  c.push_back({"outline_directory", "shapes decompose --outline DIR",
               [=](const fs::path& d) { return "shapes decompose --outline " + quoted(d); }, {2, "", "is a directory"}});
  c.push_back({"outline_100001_vertices", "an outline of 100001 vertices (a circle)",
               [=](const fs::path& d) {
                 std::ostringstream o;
                 o << "x_mm,y_mm\n";
                 for (int k = 0; k <= 100000; ++k) o << 10 * std::cos(k * 6.283185307 / 100001) << "," << 10 * std::sin(k * 6.283185307 / 100001) << "\n";
                 write_file(d / "o.csv", o.str());
                 return "shapes measure --outline " + quoted(d / "o.csv");
               },
               {2, "", "more than 100000 vertices"}});
  c.push_back({"outline_5MiB", "a 5 MiB outline file",
               [=](const fs::path& d) {
                 write_file(d / "o.csv", "x_mm,y_mm\n" + std::string(5 << 20, '#'));
                 return "shapes measure --outline " + quoted(d / "o.csv");
               },
               {2, "", "above its limit of 4 MiB"}});
  c.push_back({"assembly_types_directory", "[assembly] file whose .types.csv is a directory",
               [=](const fs::path& d) {
                 write_file(d / "a.csv", kGrainsHeader);
                 fs::create_directories(d / "a.types.csv");
                 return run(asm_scene(d, "file = \"a.csv\"\n") + " --out " + quoted(d / "out"));
               },
               {2, "assembly.file", "is a directory"}});
  c.push_back({"assembly_type_2001_circles", "a types file whose one type has 2001 circles",
               [=](const fs::path& d) {
                 write_file(d / "a.csv", kGrainsHeader);
                 std::ostringstream t;
                 t << kTypesHeader;
                 for (int k = 0; k < 2001; ++k) t << "0,t,g01,disc,,0,0,0,1," << k << "," << 1e-5 * k << ",0,0.005\n";
                 write_file(d / "a.types.csv", t.str());
                 return run(asm_scene(d, "file = \"a.csv\"\n") + " --out " + quoted(d / "out"));
               },
               {2, "", "more than 2000 circles"}});
  c.push_back({"assembly_2e7_elements", "10001 grains of a 2000-circle type: 2.0002e7 elements, above the scene limit",
               [=](const fs::path& d) {
                 std::ostringstream g, t;
                 g << "# cell_x_m=1000 cell_y_m=1000 boundary=periodic series=disc\ngrain,type,shape,series,x_m,y_m,angle_rad,scale,d_eq_m\n";
                 for (int k = 0; k < 10001; ++k) g << k << ",0,g01,disc," << 5.0 * (k % 200) << "," << 5.0 * (k / 200) << ",0,1,3\n";
                 t << kTypesHeader;
                 for (int k = 0; k < 2000; ++k) t << "0,t,g01,disc,,0,0,0,1," << k << "," << 1e-3 * k << ",0,0.002\n";
                 write_file(d / "a.csv", g.str());
                 write_file(d / "a.types.csv", t.str());
                 return run(asm_scene(d, "file = \"a.csv\"\n") + " --out " + quoted(d / "out"));
               },
               {2, "assembly", "above the limit of 20000000"}});
}

// [assembly] save: written by a real run only, after validation and engine setup.
void add_save_cases(std::vector<Made>& c) {
  const std::string save_body = "series = \"disc\"\ncount = 16\nsolid_fraction = 0.2\nsave = \"saved.csv\"\n";
  auto not_saved = [](const fs::path& d) {
    EXPECT_FALSE(fs::exists(d / "saved.csv")) << "[assembly] save written";
    EXPECT_FALSE(fs::exists(d / "saved.types.csv")) << "[assembly] save written";
  };
  c.push_back({"save_dry_run", "[assembly] save with --dry-run: nothing written",
               [=](const fs::path& d) { return run(asm_scene(d, save_body) + " --dry-run"); }, {0, "", "pipeline:"}, not_saved});
  c.push_back({"save_then_unknown_engine", "[assembly] save, then an error later in the scene",
               [=](const fs::path& d) {
                 return run(scene_file(d, "[scene]\nsteps = 10\n[assembly]\n" + save_body + kAssemblyEngines + "[[engine]]\ntype = \"nope\"\n") +
                            " --out " + quoted(d / "out"));
               },
               {2, "engine[4].type", "unknown engine 'nope'"}, not_saved});
  c.push_back({"save_then_setup_error", "[assembly] save, then an engine setup error (it was written before setup)",
               [=](const fs::path& d) {
                 return run(scene_file(d, "[scene]\nsteps = 10\n[assembly]\n" + save_body + kAssemblyEngines +
                                              "[[engine]]\ntype = \"biaxial_protocol\"\nboundary = \"walls\"\n") +
                            " --out " + quoted(d / "out"));
               },
               {2, "biaxial_protocol.boundary", "cannot run in a periodic cell"}, not_saved});
  c.push_back({"save_real_run", "[assembly] save in a real run: written (the positive control)",
               [=](const fs::path& d) { return run(asm_scene(d, save_body) + " --out " + quoted(d / "out") + " --quiet"); },
               {0, "", "outputs in"},
               [](const fs::path& d) { EXPECT_TRUE(fs::exists(d / "saved.csv") && fs::exists(d / "saved.types.csv")); }});
}

// Other subcommands.
void add_subcommand_cases(std::vector<Made>& c) {
  c.push_back({"export_from_directory", "export SCENE --from DIR",
               [=](const fs::path& d) { return "export " + scene_file(d, two_discs()) + " --from " + quoted(d); }, {2, "", "is a directory"}});
  c.push_back({"compare_series_fifo", "compare a run whose series.csv is a named pipe",
               [=](const fs::path& d) {
                 write_file(d / "a" / "summary.json", "{\"valid\": true}\n");
                 ::mkfifo((d / "a" / "series.csv").c_str(), 0600);
                 return "compare " + quoted(d / "a") + " " + quoted(finished_run(d, "b")) + " --out " + quoted(d / "cmp");
               },
               {2, "", "a named pipe"}});
}

// Inputs that are character devices. Each case is given a zero device of its own, made in its
// temporary directory by zero_device (mknod c 1 5), never the host's device. Before the
// guards these were read forever (or for 20-40 s and 2 GB, the scene); now the file type refuses
// them before they are opened.
void add_device_cases(std::vector<Made>& c) {
  auto zero = [](const fs::path& d) { return quoted(zero_device(d / "zero")); };
  c.push_back({"scene_dev_zero", "scene = a zero device (c 1 5; read for 20-40 s and 2 GB before)",
               [=](const fs::path& d) { return run(zero(d) + " --out " + quoted(d / "out")); }, {2, "", "a character device"}});
  c.push_back({"scene_symlink_to_dev_zero", "scene = a symbolic link to a zero device",
               [=](const fs::path& d) {
                 fs::create_symlink(zero_device(d / "zero"), d / "scene.toml");
                 return run(quoted(d / "scene.toml") + " --dry-run");
               },
               {2, "", "a character device"}});
  c.push_back({"outline_dev_zero", "shapes measure --outline ZERO", [=](const fs::path& d) { return "shapes measure --outline " + zero(d); },
               {2, "", "a character device"}});
  c.push_back({"assembly_file_dev_zero", "[assembly] file = ZERO (read forever before)",
               [=](const fs::path& d) {
                 const std::string node = zero_device(d / "zero").string();
                 return run(asm_scene(d, "file = \"" + node + "\"\n") + " --out " + quoted(d / "out"));
               },
               {2, "assembly.file", "character device"}});
  c.push_back({"assembly_from_dev_zero", "[assembly] from = ZERO",
               [=](const fs::path& d) {
                 const std::string node = zero_device(d / "zero").string();
                 return run(asm_scene(d, "from = \"" + node + "\"\nseries = \"round\"\n") + " --out " + quoted(d / "out"));
               },
               {2, "assembly.from", "character device"}});
  c.push_back({"shapes_assembly_dev_zero", "shapes assembly ZERO", [=](const fs::path& d) { return "shapes assembly " + zero(d); },
               {2, "", "a character device"}});
  c.push_back({"shapes_picture_dev_zero", "shapes picture ZERO --svg x.svg",
               [=](const fs::path& d) { return "shapes picture " + zero(d) + " --svg " + quoted(d / "x.svg"); }, {2, "", "a character device"}});
  c.push_back({"export_dev_zero", "export ZERO", [=](const fs::path& d) { return "export " + zero(d); }, {2, "", "a character device"}});
  c.push_back({"compare_tolerance_dev_zero", "compare --tolerance ZERO",
               [=](const fs::path& d) {
                 return "compare " + quoted(finished_run(d, "a")) + " " + quoted(finished_run(d, "b")) + " --tolerance " + zero(d) + " --out " +
                        quoted(d / "cmp");
               },
               {2, "", "a character device"}});
  c.push_back({"compare_not_a_directory", "compare ZERO as a run directory",
               [=](const fs::path& d) { return "compare " + zero(d) + " " + quoted(finished_run(d, "b")) + " --out " + quoted(d / "cmp"); },
               {2, "", "is not a run directory"}});
}

// Runs each case in its own directory under `work`. A case whose device node cannot be made (not
// root) is left out and named in the result with the reason: it is never run against the
// machine's own device instead.
std::vector<std::string> run_made(const std::vector<Made>& cases, const fs::path& work, Log& log) {
  std::vector<std::string> skipped;
  for (const Made& m : cases) {
    const fs::path dir = work / m.name;
    fs::create_directories(dir);
    std::string args;
    try {
      args = m.make(dir);
    } catch (const NodeRefused& refused) {
      std::printf("%-34s skipped: %s\n", m.name.c_str(), refused.what());
      skipped.push_back(m.name + ": " + refused.what());
      continue;
    }
    Expect e = m.expect;
    if (e.code == 2 && !fs::exists(dir / "out")) e.out = dir / "out";
    const Result r = run_clump2d(args, dir);
    log.add(m.name, m.how, r);
    check(m.name, r, e);
    if (m.after) m.after(dir);
  }
  return skipped;
}

TEST(CliHostile, MadeCases) {
  ASSERT_TRUE(fs::exists(binary())) << "build the clump2d target first: " << binary();
  const fs::path work = scratch("made");
  fs::remove_all(work);
  std::vector<Made> cases;
  add_scene_cases(cases);
  add_input_file_cases(cases);
  add_save_cases(cases);
  add_subcommand_cases(cases);
  Log log;
  const std::vector<std::string> skipped = run_made(cases, work, log);
  EXPECT_TRUE(skipped.empty()) << "these cases make no device nodes";
  log.summary("made cases");
  fs::remove_all(work);
}

TEST(CliHostile, MadeDeviceCases) {
  ASSERT_TRUE(fs::exists(binary())) << "build the clump2d target first: " << binary();
  const fs::path work = scratch("devices");
  fs::remove_all(work);
  std::vector<Made> cases;
  add_device_cases(cases);
  Log log;
  const std::vector<std::string> skipped = run_made(cases, work, log);
  log.summary("device cases");
  fs::remove_all(work);
  if (!skipped.empty()) {
    std::string why;
    for (const std::string& s : skipped) why += "\n  " + s;
    GTEST_SKIP() << skipped.size() << " of " << cases.size() << " device cases skipped, mknod refused:" << why;
  }
}

}  // namespace
