// The hostile-input corpus, part 3 (label cli): outputs that are not regular files, through the
// real `clump2d` binary. Every surface that writes a file named by the user ([assembly] save,
// shapes --table / --svg / --out, export --out, bench speed --out, a run's --out directory and its
// VTK series) is given, in a temporary directory only, a character device (mknod c 1 3 and
// c 1 7: a null and a full device of our own), a named pipe, a symbolic link to a file and one to
// a device node: each is refused with exit 2 naming the key or option, and each node is still the
// same node afterwards (type, device numbers, inode). Then the resume of a VTK series whose
// collection or frames are gone, a .pvd with a timestep of 1e999, and outlines that cannot be
// decomposed or resolved (a needle, a symbolic-link loop).
#include "cli_hostile_util.hpp"

#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <functional>

namespace {

using namespace hostile;

struct NodeId {
  mode_t type = 0;
  dev_t rdev = 0;
  ino_t ino = 0;
  bool operator==(const NodeId&) const = default;
};
NodeId node_id(const fs::path& p) {
  struct stat st {};
  if (::lstat(p.c_str(), &st) != 0) return {};
  return {static_cast<mode_t>(st.st_mode & S_IFMT), st.st_rdev, st.st_ino};
}

// A node to write onto, made at `at`, and the words of the refusal.
struct Node {
  std::string name, reason;
  std::function<bool(const fs::path& at)> make;
};

std::vector<Node> nodes() {
  auto device = [](unsigned minor) {
    return [minor](const fs::path& at) { return ::mknod(at.c_str(), S_IFCHR | 0666, makedev(1, minor)) == 0; };
  };
  return {
      {"null_device", "is a character device", device(3)},
      {"full_device", "is a character device", device(7)},
      {"fifo", "is a named pipe", [](const fs::path& at) { return ::mkfifo(at.c_str(), 0600) == 0; }},
      {"link_to_file", "is a symbolic link",
       [](const fs::path& at) {
         write_file(at.parent_path() / "users_file.txt", "the user's own file\n");
         fs::create_symlink(at.parent_path() / "users_file.txt", at);
         return true;
       }},
      {"link_to_device", "is a symbolic link",
       [](const fs::path& at) {
         if (::mknod((at.parent_path() / "device").c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) return false;
         fs::create_symlink(at.parent_path() / "device", at);
         return true;
       }},
  };
}

const std::string kAssemblyEngines =
    "[cell]\nperiodic = true\n[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = 1e7\n"
    "ks = 1e7\nmu = 0.5\n[[engine]]\ntype = \"leapfrog\"\n[[engine]]\ntype = \"critical_timestep\"\n";
const std::string kAssembly = "[assembly]\nseries = \"disc\"\ncount = 16\nsolid_fraction = 0.2\n";
const char* kSquare = "x_mm,y_mm\n0,0\n10,0\n10,10\n0,10\n";

// A surface: writes its inputs into `d` and returns the command line that writes onto `target`
// (a path inside d), the key the refusal must name, and the node's file name.
struct Surface {
  std::string name, key, target;
  std::function<std::string(const fs::path& d)> command;
};

std::vector<Surface> surfaces() {
  auto scene = [](const fs::path& d, const std::string& text) {
    write_file(d / "scene.toml", text);
    return quoted(d / "scene.toml");
  };
  auto saved_assembly = [](const fs::path& d) {
    write_file(d / "a.csv", "# cell_x_m=0.1 cell_y_m=0.1 boundary=periodic series=disc\n"
                            "grain,type,shape,series,x_m,y_m,angle_rad,scale,d_eq_m\n0,0,g01,disc,0.05,0.05,0,1,0.01\n");
    write_file(d / "a.types.csv", "type,name,shape,series,outline_file,fidelity,min_radius,max_circles,scale,circle,x_m,y_m,r_m\n"
                                  "0,t,g01,disc,,0,0,0,1,0,0,0,0.005\n");
    return quoted(d / "a.csv");
  };
  const std::string steps = "[scene]\nsteps = 10\n";
  return {
      {"assembly_save", "assembly.save", "saved.csv",
       [=](const fs::path& d) {
         return "run " + scene(d, steps + kAssembly + "save = \"saved.csv\"\n" + kAssemblyEngines) + " --out " + quoted(d / "out");
       }},
      {"assembly_save_types", "assembly.save", "saved.types.csv",
       [=](const fs::path& d) {
         return "run " + scene(d, steps + kAssembly + "save = \"saved.csv\"\n" + kAssemblyEngines) + " --out " + quoted(d / "out");
       }},
      {"shapes_assembly_svg", "--svg", "picture.svg",
       [=](const fs::path& d) { return "shapes assembly " + scene(d, steps + kAssembly + kAssemblyEngines) + " --svg " + quoted(d / "picture.svg"); }},
      {"shapes_assembly_out", "--out", "grains.csv",
       [=](const fs::path& d) { return "shapes assembly " + scene(d, steps + kAssembly + kAssemblyEngines) + " --out " + quoted(d / "grains.csv"); }},
      {"shapes_decompose_table", "--table", "table.csv",
       [=](const fs::path& d) {
         write_file(d / "sq.csv", kSquare);
         return "shapes decompose --outline " + quoted(d / "sq.csv") + " --table " + quoted(d / "table.csv");
       }},
      {"shapes_measure_svg", "--svg", "picture.svg",
       [=](const fs::path& d) {
         write_file(d / "sq.csv", kSquare);
         return "shapes measure --outline " + quoted(d / "sq.csv") + " --svg " + quoted(d / "picture.svg");
       }},
      {"shapes_picture_svg", "--svg", "picture.svg",
       [=](const fs::path& d) { return "shapes picture " + saved_assembly(d) + " --svg " + quoted(d / "picture.svg"); }},
      {"shapes_generate_out", "--out", "lib/metrics.csv",
       [=](const fs::path& d) { return "shapes generate --out " + quoted(d / "lib"); }},
      {"export_out", "--out", "scene.json",
       [=](const fs::path& d) { return "export " + scene(d, two_discs()) + " --out " + quoted(d / "scene.json"); }},
      {"bench_speed_out", "--out", "speed.csv",
       [=](const fs::path& d) { return "bench speed --series disc --grains 20 --steps 1 --out " + quoted(d / "speed.csv"); }},
      {"run_out_summary", "--out", "out/summary.json",
       [=](const fs::path& d) { return "run " + scene(d, two_discs()) + " --out " + quoted(d / "out"); }},
      {"run_out_checkpoint", "--out", "out/checkpoint.state",
       [=](const fs::path& d) { return "run " + scene(d, two_discs()) + " --out " + quoted(d / "out"); }},
      {"run_out_pvd", "--out", "out/vtk_elements.pvd",
       [=](const fs::path& d) {
         std::string t = two_discs();
         t.replace(t.find("[scene]\n"), 8, "[scene]\nvtk_interval = 2\n");
         return "run " + scene(d, t) + " --out " + quoted(d / "out");
       }},
      // compare checks every name it writes in --out before it reads a run (the runs need not exist).
      {"compare_out_png", "--out", "cmp/sin_phi.png",
       [=](const fs::path& d) { return "compare " + quoted(d / "a") + " " + quoted(d / "b") + " --out " + quoted(d / "cmp"); }},
      {"compare_out_json", "--out", "cmp/compare.json",
       [=](const fs::path& d) { return "compare " + quoted(d / "a") + " " + quoted(d / "b") + " --out " + quoted(d / "cmp"); }},
      // report: one finished case of the paper's manifest is enough to reach its writers.
      {"report_out_md", "--out", "rep/report.md",
       [=](const fs::path& d) {
         fs::create_directories(d / "results" / "cases");
         fs::create_directories(d / "results" / "runs" / "high_p1");
         fs::copy_file(fs::path(CLUMP2D_SOURCE_DIR) / "cases" / "paper" / "manifest.json", d / "results" / "cases" / "manifest.json");
         write_file(d / "results" / "runs" / "high_p1" / "summary.json",
                    "{\"valid\": true, \"phi_max_deg\": 30.0, \"grains\": 1000, \"elements\": 25624}\n");
         return "report " + quoted(d / "results") + " --out " + quoted(d / "rep");
       }},
      {"run_out_vtk_frame", "--out", "out/vtk/elements_000000000002.vtp",
       [=](const fs::path& d) {
         std::string t = two_discs();
         t.replace(t.find("[scene]\n"), 8, "[scene]\nvtk_interval = 2\n");
         return "run " + scene(d, t) + " --out " + quoted(d / "out");
       }},
  };
}

TEST(CliHostileOutputs, NoWriterReplacesANodeThatIsNotARegularFile) {
  ASSERT_TRUE(fs::exists(binary())) << "build the clump2d target first: " << binary();
  const fs::path work = scratch("outputs");
  fs::remove_all(work);
  Log log;
  int made = 0;
  for (const Surface& s : surfaces())
    for (const Node& n : nodes()) {
      const std::string name = s.name + "_" + n.name;
      const fs::path d = work / name;
      fs::create_directories((d / s.target).parent_path());
      if (!n.make(d / s.target)) {
        std::printf("%-44s skipped: mknod not permitted here\n", name.c_str());
        continue;
      }
      ++made;
      const NodeId before = node_id(d / s.target);
      const std::string args = s.command(d);
      const Result r = run_clump2d(args, d / "log");
      log.add(name, s.target, r);
      check(name, r, Expect(2, s.key, n.reason));
      EXPECT_EQ(node_id(d / s.target), before) << name << ": " << s.target << " was replaced";
      if (fs::exists(d / "users_file.txt")) {
        EXPECT_EQ(slurp(d / "users_file.txt"), "the user's own file\n") << name;
      }
      for (const fs::path& written : {d / "saved.csv", d / "saved.types.csv", d / "scene.json", d / "out" / "series.csv"})
        if (written != d / s.target) {
          EXPECT_FALSE(fs::exists(fs::symlink_status(written))) << name << ": wrote " << written;
        }
    }
  log.summary("output nodes");
  EXPECT_GE(made, 3 * static_cast<int>(surfaces().size()));
  fs::remove_all(work);
}

}  // namespace

namespace {

std::string vtk_scene() {
  std::string t = two_discs();
  t.replace(t.find("steps = 10\n"), 11, "steps = 100\ncheckpoint_interval = 50\nvtk_interval = 2\n");
  return t;
}

// A run killed at step 60 (its checkpoint at step 50) with a VTK frame every 2 steps.
fs::path killed_run(const fs::path& d) {
  write_file(d / "scene.toml", vtk_scene());
  const Result r = run_clump2d("run " + quoted(d / "scene.toml") + " --out " + quoted(d / "out") + " --quiet", d / "log_kill",
                               "CLUMP2D_TEST_INTERRUPT=kill@60");
  EXPECT_EQ(r.code, 128 + 9) << r.err;
  EXPECT_TRUE(fs::exists(d / "out" / "checkpoint.state"));
  return d / "out";
}

std::string resume(const fs::path& d) { return "run " + quoted(d / "scene.toml") + " --out " + quoted(d / "out") + " --resume --quiet"; }

TEST(CliHostileOutputs, ResumeRefusesAVtkSeriesItCannotContinueExactly) {
  ASSERT_TRUE(fs::exists(binary())) << "build the clump2d target first: " << binary();
  const fs::path work = scratch("resume_vtk");
  fs::remove_all(work);
  Log log;
  // The uninterrupted run, and a killed one resumed as it is: the collections are byte-identical.
  write_file(work / "whole" / "scene.toml", vtk_scene());
  ASSERT_EQ(run_clump2d("run " + quoted(work / "whole" / "scene.toml") + " --out " + quoted(work / "whole" / "out") + " --quiet",
                        work / "whole" / "log").code, 0);
  const std::string whole = slurp(work / "whole" / "out" / "vtk_elements.pvd");
  EXPECT_EQ(std::count(whole.begin(), whole.end(), '\n'), 51 + 5) << "frames 0, 2, ..., 100 and 5 lines of tags";
  killed_run(work / "resumed");
  const Result ok = run_clump2d(resume(work / "resumed"), work / "resumed" / "log");
  log.add("resume_intact", "kill@60, --resume", ok);
  EXPECT_EQ(ok.code, 0) << ok.err;
  for (const char* f : {"vtk_elements.pvd", "vtk_grains.pvd", "vtk_contacts.pvd", "vtk_boundary.pvd", "series.csv"})
    EXPECT_EQ(slurp(work / "resumed" / "out" / f), slurp(work / "whole" / "out" / f)) << f;

  struct Broken {
    std::string name, how;
    std::function<void(const fs::path& out)> damage;
    Expect expect;
  };
  const std::vector<Broken> cases = {
      {"resume_pvd_removed", "vtk_elements.pvd removed (exit 0 with 50 of 101 frames listed before)",
       [](const fs::path& out) { fs::remove(out / "vtk_elements.pvd"); }, {2, "--resume", "(the collection is missing)"}},
      {"resume_vtk_dir_removed", "vtk/ removed (exit 0 listing frames that do not exist before)",
       [](const fs::path& out) { fs::remove_all(out / "vtk"); }, {2, "--resume", "which is missing or not a regular file"}},
      {"resume_frame_removed", "one frame before the checkpoint removed",
       [](const fs::path& out) { fs::remove(out / "vtk" / "grains_000000000020.vtp"); }, {2, "--resume", "which is missing"}},
      {"resume_pvd_timestep_1e999", "a .pvd timestep of 1e999 (exit 1 \"stod\" before)",
       [](const fs::path& out) {
         std::string t = slurp(out / "vtk_contacts.pvd");
         t.replace(t.find("timestep=\"0\""), 12, "timestep=\"1e999\"");
         write_file(out / "vtk_contacts.pvd", t);
       },
       {2, "timestep", "'1e999' is not a finite number"}},
      {"resume_pvd_timestep_garbage", "a .pvd timestep of 0junk",
       [](const fs::path& out) {
         std::string t = slurp(out / "vtk_boundary.pvd");
         t.replace(t.find("timestep=\"0\""), 12, "timestep=\"0junk\"");
         write_file(out / "vtk_boundary.pvd", t);
       },
       {2, "timestep", "'0junk' is not a finite number"}},
      {"resume_pvd_fifo", "vtk_elements.pvd replaced by a named pipe",
       [](const fs::path& out) {
         fs::remove(out / "vtk_elements.pvd");
         ::mkfifo((out / "vtk_elements.pvd").c_str(), 0600);
       },
       {2, "--out", "is a named pipe"}},
  };
  for (const Broken& b : cases) {
    const fs::path d = work / b.name;
    const fs::path out = killed_run(d);
    b.damage(out);
    const std::string partial = slurp(out / ".series.csv.partial"), checkpoint = slurp(out / "checkpoint.state");
    const Result r = run_clump2d(resume(d), d / "log");
    log.add(b.name, b.how, r);
    check(b.name, r, b.expect);
    EXPECT_EQ(slurp(out / ".series.csv.partial"), partial) << b.name << ": the partial series was rewritten";
    EXPECT_EQ(slurp(out / "checkpoint.state"), checkpoint) << b.name;
    EXPECT_FALSE(fs::exists(out / "summary.json")) << b.name;
  }
  log.summary("resume of a VTK series");
  fs::remove_all(work);
}

TEST(CliHostileOutputs, OutlinePathsThatCannotBeResolved) {
  ASSERT_TRUE(fs::exists(binary())) << "build the clump2d target first: " << binary();
  const fs::path work = scratch("outline_paths");
  fs::remove_all(work);
  Log log;
  const fs::path d = work / "loop";
  fs::create_directories(d);
  fs::create_symlink("loop.csv", d / "loop.csv");  // a link to itself: ELOOP on every lookup
  write_file(d / "scene.toml", "[scene]\nsteps = 10\n[assembly]\ncount = 16\n[[assembly.shape]]\noutline = \"loop.csv\"\n"
                               "units = \"mm\"\nfraction = 1.0\n" + kAssemblyEngines);
  const Result entry = run_clump2d("run " + quoted(d / "scene.toml") + " --out " + quoted(d / "out"), d / "log1");
  log.add("outline_symlink_loop_entry", "[[assembly.shape]] outline = a symbolic-link loop (exit 1 \"filesystem error\" before)", entry);
  check("outline_symlink_loop_entry", entry, Expect(2, "assembly.shape[0].outline", "cannot be reached", d / "out"));
  const Result measure = run_clump2d("shapes measure --outline " + quoted(d / "loop.csv"), d / "log2");
  log.add("outline_symlink_loop_measure", "shapes measure --outline LOOP", measure);
  check("outline_symlink_loop_measure", measure, Expect(2, "", "cannot be reached"));
  log.summary("outline paths");
  fs::remove_all(work);
}

}  // namespace
