// Renumbering grains (and their elements) in spatial order, so that grains near each
// other in space are near each other in memory.
//
// Why: the pair passes stream the candidate list sorted by element index (a, b) and gather the
// positions of element b and of both grains. With grains numbered as generated (random order) or as
// tiled (copy by copy), b and the grains of a pair lie anywhere in the arrays: at 64k grains these
// are 20 MB of element and 7 MB of grain data, every gather a cache miss, and the cost per
// element-step grows with the grain count (docs/speed.md). In spatial order the neighbours of a
// grain are mostly a few hundred entries away, so the gathers hit lines the pass just used, and on
// several threads each thread's pairs mostly touch the grains it integrated itself.
//
// The order is row-major in bands (as LAMMPS' atom_modify sort bins atoms): the cell is cut into
// horizontal bands about one grain spacing high, the bands are taken bottom to top and the grains
// of a band by x. A grain's neighbours then lie in its band or the two next to it, at most ~2
// bands of grains away in index (at 64k grains: ~500 grains, ~5k elements, ~200 kB of the
// arrays the passes gather: an L2-sized window), except across the periodic seam. Not a Morton
// (Z-order) curve: its neighbours are near on average but heavy-tailed (across the top-level
// quadrant boundary they are N/2 apart); docs/speed.md has the comparison.
//
// Grain ids change: every output written after the renumbering (state files, VTK, per-grain data)
// uses the new ids, consistently. Hence it is an explicit choice (`[scene] grain_order = "spatial"`,
// `clump2d bench speed --order spatial`), made before the engines are set up, not something the
// engine does behind the user's back mid-run.
#pragma once

#include <cstddef>
#include <vector>

namespace clump2d {

struct Scene;

// The number of bands for G grains in a domain of width w and height h (m): h over the grain
// spacing sqrt(w h / G), at least 1.
int spatial_band_count(std::size_t grains, double width, double height);

// Renumbers the grains of s in band order of their centroids (reduced coordinates of the periodic
// cell, wrapped into [0, 1); the centroids' bounding box in an open domain): band of v, then u,
// ties in the old order.
// Elements follow their grains (kept in their order within a grain); element pairs and wall pairs
// are re-pointed with their history (pairs turned round to keep a < b, flip_pair with the scene's
// laws' convention), sorted as the collider sorts them, and the collider is asked to rebuild.
// Call it before the engines' setup: engines that keep per-grain state are not renumbered.
// Returns new_to_old: grain i of the result is grain new_to_old[i] of the input.
std::vector<int> order_grains_spatially(Scene& s);

}  // namespace clump2d
