// Mixtures (internal to standalone/shapes): the [[assembly.shape]] entries of an [assembly] table,
// each an own outline (file + explicit units) or a disc, with a fraction by number or by mass, and
// the draw that gives every grain its entry. Rules (standalone/shapes/README.md, "Mixtures"):
//  - sizes: the assembly's one gsd, drawn exactly as the series form draws them (stratified, then
//    shuffled); the entry is then chosen per grain, walking the grains from the largest drawn
//    diameter down (ties: draw order), so that every entry gets its share of every part of the gsd;
//  - fraction_by = "number": counts by largest remainder (floor(f_k n), the leftover grains to the
//    largest remainders, ties to the earlier entry), handed out in that walk by quota (the entry
//    furthest below count_k x (j+1)/n after j grains);
//  - fraction_by = "mass" (mass = disc-union area x the scene's one density, per unit thickness):
//    each grain goes to the entry furthest below its target share of the mass placed so far
//    including this grain; the realized mass fractions are within one largest grain's area over the
//    total area of their targets.
#pragma once

#include <string>
#include <toml++/toml.h>
#include <vector>

#include "shapes/assembly_input.hpp"
#include "shapes/assembly_types.hpp"
#include "shapes/shape_library.hpp"

namespace clump2d {

struct MixtureEntry {
  BaseShape base;            // decomposed at unit size; base.key = base.shape = the entry's name
  double fraction = 1.0;     // target share of the grains, by number or by mass (Mixture::basis)
  std::vector<Point> ring;   // an outline entry's vertices (m), read and validated, before decomposition
};

struct Mixture {
  std::string basis = "number";  // "number" | "mass"
  std::vector<MixtureEntry> entries;
};

// Reads assembly.shape (every entry's keys, outline file and units, fractions summing to 1) and
// assembly.fraction_by, and decomposes each entry once. Errors name "assembly.shape[k].<key>".
Mixture read_mixture(const Context& ctx, const toml::table& assembly, const Options& o);

// Draws o.count grains of the mixture into `a` (types and unplaced grains, in draw order) from rng,
// and records the realized fractions in a.report.shares and the entries in a.notes.
void draw_mixture(Assembly& a, const Mixture& m, const Options& o, Rng& rng);

}  // namespace clump2d
