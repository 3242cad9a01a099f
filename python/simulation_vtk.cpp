// VTK frames written from Python (docs/python.md, Control): the run's series writer
// (run/vtk_frames.hpp) under the run's output rules (core/output_target.hpp).
#include <cstdio>
#include <filesystem>

#include "core/input_error.hpp"
#include "core/output_target.hpp"
#include "scene_lock.hpp"
#include "simulation.hpp"

namespace clump2d::py_module {

void Simulation::write_vtk(const std::string& dir) {
  const SceneLock hold(lock_);
  refuse_if_failed("write_vtk");
  refuse_non_finite_state("write_vtk");
  namespace fs = std::filesystem;
  const fs::path d = fs::absolute(dir);
  std::error_code ec;
  // The run's output rules (core/output_target.hpp): the directory itself, its vtk/ folder, the
  // collections and this frame's files replace only what is absent or a regular file.
  const fs::file_status st = fs::symlink_status(d, ec);
  if (fs::is_symlink(st) || (fs::exists(st) && !fs::is_directory(st)))
    throw InputError(d.string(), "dir", "exists and is not a directory (a link, a device, a pipe, a file): nothing written");
  const fs::file_status vst = fs::symlink_status(d / "vtk", ec);
  if (fs::is_symlink(vst) || (fs::exists(vst) && !fs::is_directory(vst)))
    throw InputError((d / "vtk").string(), "dir", "exists and is not a directory: nothing written");
  char step[32];
  std::snprintf(step, sizeof step, "%012lld", static_cast<long long>(loaded_.scene.step));
  for (const char* set : {"elements", "grains", "contacts", "boundary"}) {
    check_output_target(d / (std::string("vtk_") + set + ".pvd"), "", "dir");
    check_output_target(d / "vtk" / (std::string(set) + "_" + step + ".vtp"), "", "dir");
  }
  auto& series = vtk_series_[d.string()];
  if (!series) series = std::make_unique<VtkSeries>(d, 1);
  series->write(loaded_.scene, {});
}

}  // namespace clump2d::py_module
