// The hostile corpus of the picture commands (issue 33 items 4 and 5; cases/tests/hostile/README.md):
// `clump2d render` and `clump2d plot` given a missing run directory, a bad --frame, an unknown
// field or panel, outputs that are named pipes or dangling symbolic links (made here, in a
// temporary directory), and a series with nan and inf in it. Each refusal is exit 2 with the key,
// within the corpus' 2 s, and writes nothing; a FIFO stays a FIFO.
#include <sys/stat.h>

#include "cli_hostile_util.hpp"

namespace {

using namespace hostile;

struct Case {
  std::string name, how;
  std::function<std::string(const fs::path& dir)> make;
  Expect expect;
  std::function<void(const fs::path& dir)> after = {};
};

// A finished run with VTK frames at steps 0, 5, 10 (three frames): two discs, 10 steps.
fs::path run_with_frames(const fs::path& d) {
  write_file(d / "scene.toml", "[scene]\nsteps = 10\ndt = 1e-6\nvtk_interval = 5\n\n[[grain]]\nelements = [[0.0, 0.0, 0.01]]\n"
                               "[[grain]]\nelements = [[0.03, 0.0, 0.01]]\n" + kEngines);
  const Result r = run_clump2d("run " + quoted(d / "scene.toml") + " --out " + quoted(d / "run") + " --quiet", d / "setup");
  if (r.code != 0) throw std::runtime_error("the frames' run failed: " + r.err);
  return d / "run";
}

// A run directory without a shear stage whose series holds nan and inf (another engine's gaps, a
// blow-up's last rows).
fs::path run_with_nan(const fs::path& d) {
  std::string s = "step,time,stage,kinetic,elastic,coordination,unbalanced,p,q,energy_error\n";
  for (int i = 0; i < 20; ++i) {
    const std::string t = std::to_string(0.001 * i);
    s += std::to_string(i) + "," + t + ",run," + (i == 7 ? "nan" : i == 8 ? "inf" : "1.5") + ",0.5," +
         (i > 15 ? "nan" : "2.0") + ",0.1,1e5,2e4,1e-16\n";
  }
  write_file(d / "pile" / "series.csv", s);
  write_file(d / "pile" / "summary.json", "{\"valid\": true, \"scene\": \"pile\"}\n");
  return d / "pile";
}

std::string render(const fs::path& run, const std::string& rest) { return "render " + quoted(run) + " " + rest; }

void fifo_still_there(const fs::path& p) {
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(p))) << p << " must stay a named pipe";
}

void add_render_cases(std::vector<Case>& c) {
  c.push_back({"render_missing_run_dir", "render a run directory that does not exist",
               [](const fs::path& d) { return render(d / "no_such_run", "--frame 0 --out " + quoted(d / "out")); },
               {2, "run_dir", "not a directory"}});
  c.push_back({"render_no_frames", "render a run without VTK frames or snapshots",
               [](const fs::path& d) {
                 write_file(d / "run" / "series.csv", "step,time\n0,0\n");
                 return render(d / "run", "--frame 0 --out " + quoted(d / "out"));
               },
               {2, "run_dir", "no frames"}});
  c.push_back({"render_frame_out_of_range", "--frame 3 of a run with 3 frames (0 .. 2)",
               [](const fs::path& d) { return render(run_with_frames(d), "--frame 3 --out " + quoted(d / "out")); },
               {2, "--frame", "the run has 3 frames, 0 .. 2"}});
  c.push_back({"render_frame_negative", "--frame -1",
               [](const fs::path& d) { return render(run_with_frames(d), "--frame -1 --out " + quoted(d / "out")); },
               {2, "--frame", "out of range"}});
  c.push_back({"render_frame_not_integer", "--frame 1e3",
               [](const fs::path& d) { return render(run_with_frames(d), "--frame 1e3 --out " + quoted(d / "out")); },
               {2, "--frame", "not an integer"}});
  c.push_back({"render_frame_huge", "--frame 10^30",
               [](const fs::path& d) {
                 return render(run_with_frames(d), "--frame 1000000000000000000000000000000 --out " + quoted(d / "out"));
               },
               {2, "--frame", "out of range"}});
  c.push_back({"render_no_frame_choice", "neither --frame, --all nor --list",
               [](const fs::path& d) { return render(run_with_frames(d), "--out " + quoted(d / "out")); },
               {2, "--frame", "give one of --frame N, --all or --list"}});
  c.push_back({"render_color_by_unknown", "--color-by temperature",
               [](const fs::path& d) { return render(run_with_frames(d), "--frame 0 --color-by temperature --out " + quoted(d / "out")); },
               {2, "--color-by", "unknown field"}});
  c.push_back({"render_out_fifo", "--out a named pipe",
               [](const fs::path& d) {
                 ::mkfifo((d / "pipe").c_str(), 0600);
                 return render(run_with_frames(d), "--frame 0 --out " + quoted(d / "pipe"));
               },
               {2, "--out", "a named pipe, not a directory"}, [](const fs::path& d) { fifo_still_there(d / "pipe"); }});
  c.push_back({"render_out_dangling_symlink", "--out a symbolic link to nothing",
               [](const fs::path& d) {
                 fs::create_symlink(d / "nowhere", d / "link");
                 return render(run_with_frames(d), "--frame 0 --out " + quoted(d / "link"));
               },
               {2, "--out", "a symbolic link, not a directory"},
               [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "nowhere")) << "nothing made through the link"; }});
  c.push_back({"render_frame_png_fifo", "frame_000001.png in --out is a named pipe",
               [](const fs::path& d) {
                 fs::create_directories(d / "pics");
                 ::mkfifo((d / "pics" / "frame_000001.png").c_str(), 0600);
                 return render(run_with_frames(d), "--all --out " + quoted(d / "pics"));
               },
               {2, "--out", "a named pipe: an output replaces only a regular file"},
               [](const fs::path& d) {
                 fifo_still_there(d / "pics" / "frame_000001.png");
                 EXPECT_FALSE(fs::exists(d / "pics" / "frame_000000.png")) << "refused before anything is drawn";
               }});
  c.push_back({"render_mp4_dangling_symlink", "render.mp4 in --out is a symbolic link to nothing",
               [](const fs::path& d) {
                 fs::create_directories(d / "pics");
                 fs::create_symlink(d / "elsewhere.mp4", d / "pics" / "render.mp4");
                 return render(run_with_frames(d), "--all --out " + quoted(d / "pics"));
               },
               {2, "--out", "a symbolic link"}, [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "elsewhere.mp4")); }});
}

void add_plot_cases(std::vector<Case>& c) {
  c.push_back({"plot_missing_run_dir", "plot a run directory that does not exist",
               [](const fs::path& d) { return "plot " + quoted(d / "no_such_run") + " --out " + quoted(d / "out"); },
               {2, "run_dir", "not a directory"}});
  c.push_back({"plot_nan_series", "series.csv with nan and inf: drawn as gaps, counted on stderr, exit 0",
               [](const fs::path& d) { return "plot " + quoted(run_with_nan(d)) + " --out " + quoted(d / "figs"); },
               {0, "", "energy.png"},
               [](const fs::path& d) {
                 const std::string err = slurp(d / "stderr");
                 EXPECT_NE(err.find("not finite numbers, drawn as gaps: coordination (4 rows), kinetic (2 rows)"), std::string::npos)
                     << err;
                 EXPECT_TRUE(fs::exists(d / "figs" / "coordination.svg"));
               }});
  c.push_back({"plot_shear_panel_without_shear", "--panels pq for a run without a shear stage",
               [](const fs::path& d) { return "plot " + quoted(run_with_nan(d)) + " --panels pq --out " + quoted(d / "out"); },
               {2, "--panels", "has no shear-stage rows"}});
  c.push_back({"plot_unknown_panel", "--panels energy,fabric",
               [](const fs::path& d) { return "plot " + quoted(run_with_nan(d)) + " --panels energy,fabric --out " + quoted(d / "out"); },
               {2, "--panels", "unknown panel fabric"}});
  c.push_back({"plot_smooth_even", "--smooth 4 (a centred window needs an odd count)",
               [](const fs::path& d) { return "plot " + quoted(run_with_nan(d)) + " --smooth 4 --out " + quoted(d / "out"); },
               {2, "--smooth", "not an odd whole number"}});
  c.push_back({"plot_label_count", "--label twice for one run",
               [](const fs::path& d) {
                 return "plot " + quoted(run_with_nan(d)) + " --label a --label b --out " + quoted(d / "out");
               },
               {2, "--label", "given 2 times for 1 runs"}});
  c.push_back({"plot_format_unknown", "--format gif",
               [](const fs::path& d) { return "plot " + quoted(run_with_nan(d)) + " --format gif --out " + quoted(d / "out"); },
               {2, "--format", "unknown format gif"}});
  c.push_back({"plot_out_fifo", "--out a named pipe",
               [](const fs::path& d) {
                 ::mkfifo((d / "pipe").c_str(), 0600);
                 return "plot " + quoted(run_with_nan(d)) + " --out " + quoted(d / "pipe");
               },
               {2, "--out", "not a directory"}, [](const fs::path& d) { fifo_still_there(d / "pipe"); }});
  c.push_back({"plot_out_dangling_symlink", "--out a symbolic link to nothing",
               [](const fs::path& d) {
                 fs::create_symlink(d / "nowhere", d / "link");
                 return "plot " + quoted(run_with_nan(d)) + " --out " + quoted(d / "link");
               },
               {2, "--out", "a symbolic link"}, [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "nowhere")); }});
  c.push_back({"plot_figure_fifo", "energy.pdf in --out is a named pipe",
               [](const fs::path& d) {
                 fs::create_directories(d / "figs");
                 ::mkfifo((d / "figs" / "energy.pdf").c_str(), 0600);
                 return "plot " + quoted(run_with_nan(d)) + " --format pdf --out " + quoted(d / "figs");
               },
               {2, "--out", "output is not a regular file"},
               [](const fs::path& d) {
                 fifo_still_there(d / "figs" / "energy.pdf");
                 EXPECT_FALSE(fs::exists(d / "figs" / "coordination.pdf")) << "refused before anything is drawn";
               }});
  c.push_back({"shapes_png_fifo", "shapes assembly --png a named pipe",
               [](const fs::path& d) {
                 ::mkfifo((d / "a.png").c_str(), 0600);
                 return "shapes assembly " + quoted(kSource / "tests" / "reference" / "scenes" / "mixture_spatial.toml") +
                        " --png " + quoted(d / "a.png");
               },
               {2, "--png", "is a named pipe"}, [](const fs::path& d) { fifo_still_there(d / "a.png"); }});
}

TEST(CliHostileRender, PictureCommands) {
  ASSERT_TRUE(fs::exists(binary())) << "build the clump2d target first: " << binary();
  const fs::path work = scratch("render");
  fs::remove_all(work);
  std::vector<Case> cases;
  add_render_cases(cases);
  add_plot_cases(cases);
  Log log;
  for (const Case& k : cases) {
    const fs::path dir = work / k.name;
    fs::create_directories(dir);
    const std::string args = k.make(dir);
    Expect e = k.expect;
    if (e.code == 2 && !fs::exists(dir / "out")) e.out = dir / "out";
    const Result r = run_clump2d(args, dir);
    log.add(k.name, k.how, r);
    check(k.name, r, e);
    if (k.after) k.after(dir);
  }
  log.summary("picture cases");
  fs::remove_all(work);
}

}  // namespace
