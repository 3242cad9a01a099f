// `[[wall]] box = MARGIN`: four walls around the grains as placed (YADE utils.aabbWalls; LIGGGHTS
// a region block with fix wall/gran), for scenes that want a closed box without computing the
// wall lines by hand. docs/scene-format.md, "A wall box around the grains".
#pragma once

#include <string>
#include <vector>

#include "core/params.hpp"
#include "core/scene.hpp"

namespace clump2d {

// The keys of a box entry: `box` only (a box entry takes no name, point, normal or velocity).
std::vector<ParamSpec> wall_box_specs();

// The four walls left, right, bottom, top (the biaxial box's names), each `margin` m outside the
// axis-aligned bounding box of every element circle (world positions, so call it after the grains
// are placed), normals pointing inwards, at rest. Throws InputError(file, key) in a periodic cell
// (a box inside a periodic cell is a second, contradicting boundary) and when the scene already
// has a wall of one of these names.
std::vector<Wall> wall_box_around_grains(Scene& s, double margin, const std::string& file, const std::string& key);

}  // namespace clump2d
