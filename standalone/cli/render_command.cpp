#include "render_command.hpp"

#include <memory>
#include <string>
#include <vector>

#include "python_script.hpp"

namespace clump2d {

namespace {
struct RenderArgs {
  std::string run;
  bool all = false, list = false, no_mp4 = false;
  std::string frame, out, color_by, width, force_width, fps;
  std::string python = "/usr/bin/python3.11";
};
}  // namespace

void register_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* rd = app.add_subcommand(
      "render", "PNG frames of a run's VTK output without a display (grains coloured by a field, contact forces as "
                "lines of width proportional to |f|, walls and cell), and an MP4 of them when ffmpeg is installed");
  rd->add_option("run_dir", args->run, "run directory (vtk_*.pvd from [scene] vtk_interval, or snapshot_*.vtp)")->required();
  auto* frame = rd->add_option("--frame", args->frame, "the frame to draw, numbered from 0 in time order (--list)");
  auto* all = rd->add_flag("--all", args->all, "every frame, and render.mp4 when ffmpeg is installed")->excludes(frame);
  rd->add_flag("--list", args->list, "print the frames (number, time in s, step, file) and draw nothing")
      ->excludes(frame)
      ->excludes(all);
  rd->add_option("--out", args->out, "directory for frame_<N>.png, render.json, render.mp4 (default RUN_DIR/render)");
  rd->add_option("--color-by", args->color_by,
                 "grain field: speed (default), spin, orientation, displacement, force, torque, mass, area, type, grain, "
                 "none");
  rd->add_option("--width", args->width, "picture width in pixels (default 1000)");
  rd->add_option("--force-width", args->force_width, "line width in points of the largest contact force (default 4)");
  rd->add_option("--fps", args->fps, "MP4 frames per second (default 10)");
  rd->add_flag("--no-mp4", args->no_mp4, "frames only, even with --all and ffmpeg installed");
  rd->add_option("--python", args->python, "interpreter with matplotlib and VTK");
  rd->callback([args] {
    std::vector<std::string> rest = {args->run};
    if (args->all) rest.push_back("--all");
    if (args->list) rest.push_back("--list");
    if (args->no_mp4) rest.push_back("--no-mp4");
    // Type and range checks are the script's (exit 2 naming the option), so that CLI and script agree.
    for (const auto& [flag, value] : {std::pair<const char*, const std::string&>{"--frame", args->frame},
                                      {"--out", args->out},
                                      {"--color-by", args->color_by},
                                      {"--width", args->width},
                                      {"--force-width", args->force_width},
                                      {"--fps", args->fps}})
      if (!value.empty()) rest.insert(rest.end(), {flag, value});
    run_python_script(args->python, repository_script("render_run.py", "CLUMP2D_RENDER_SCRIPT"), rest);
  });
}

}  // namespace clump2d
