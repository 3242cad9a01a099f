#include "core/vtk_writer.hpp"

#include <sstream>

#include "core/scene.hpp"
#include "core/state_io.hpp"

namespace clump2d {

void write_vtk_snapshot(const Scene& s, const std::filesystem::path& path) {
  const auto& el = s.elements;
  const std::size_t n = el.size();
  std::ostringstream o;
  o.precision(10);
  o << "# vtk DataFile Version 3.0\nclump2d step " << s.step << " stage " << s.stage << "\nASCII\nDATASET POLYDATA\n";
  // Points: element centres, then the image end of every touching pair (so periodic contacts draw
  // as short lines, not across the cell).
  std::size_t touching = 0;
  for (const ElementPair& p : s.pairs) touching += p.touching ? 1 : 0;
  o << "POINTS " << n + touching << " double\n";
  for (std::size_t e = 0; e < n; ++e) o << el.wx[e] << " " << el.wy[e] << " 0\n";
  for_each_pair_in_order(s.pairs, [&](const ElementPair& p) {
    if (!p.touching) return;
    const Vec2 img = s.image_offset(p.image_x, p.image_y);
    o << el.wx[p.b] + img.x << " " << el.wy[p.b] + img.y << " 0\n";
  });
  o << "VERTICES " << n << " " << 2 * n << "\n";
  for (std::size_t e = 0; e < n; ++e) o << "1 " << e << "\n";
  o << "LINES " << touching << " " << 3 * touching << "\n";
  std::size_t k = n;
  for_each_pair_in_order(s.pairs, [&](const ElementPair& p) {
    if (p.touching) o << "2 " << p.a << " " << k++ << "\n";
  });
  o << "POINT_DATA " << n + touching << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (std::size_t e = 0; e < n; ++e) o << el.radius[e] << "\n";
  for (std::size_t i = 0; i < touching; ++i) o << 0 << "\n";
  o << "SCALARS grain int 1\nLOOKUP_TABLE default\n";
  for (std::size_t e = 0; e < n; ++e) o << el.grain[e] << "\n";
  for (std::size_t i = 0; i < touching; ++i) o << -1 << "\n";
  o << "CELL_DATA " << n + touching << "\nSCALARS normal_force double 1\nLOOKUP_TABLE default\n";
  for (std::size_t e = 0; e < n; ++e) o << 0 << "\n";
  for_each_pair_in_order(s.pairs, [&](const ElementPair& p) {
    if (p.touching) o << p.normal_force << "\n";
  });
  o << "SCALARS shear_force double 1\nLOOKUP_TABLE default\n";
  for (std::size_t e = 0; e < n; ++e) o << 0 << "\n";
  for_each_pair_in_order(s.pairs, [&](const ElementPair& p) {
    if (p.touching) o << p.shear_force << "\n";
  });
  write_file_atomic(path, o.str());
}

}  // namespace clump2d
