// Legacy-VTK snapshot (ParaView opens it): elements as points with radius and grain id (render
// with a Glyph filter, scale by radius), contacts as lines between element centres carrying the
// normal and tangential force.
#pragma once

#include <filesystem>

namespace clump2d {
struct Scene;
void write_vtk_snapshot(const Scene& scene, const std::filesystem::path& path);
}  // namespace clump2d
