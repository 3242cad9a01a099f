// The contact counts behind the series' `coordination` and biaxial stage 2's load-bearing test
// (label unit): coordination_number counts distinct touching grain pairs (a clump pair touching at
// two points is one contact), load_bearing_coordination adds the distinct touching grain-wall
// pairs, and the threshold kMinLoadBearingCoordination sits between the two cases below.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "protocols/observables.hpp"
#include "engine_test_util.hpp"

namespace {

using namespace clump2d;

// Four dimers (two elements each) in a box of four walls; no engine runs, the contact lists are
// written by hand.
LoadedScene four_dimers() {
  std::string t = "[scene]\ndensity = 2000\ndt = 1e-6\nsteps = 1\n"
                  "[[wall]]\nname = \"left\"\npoint = [0.0, 0.0]\nnormal = [1.0, 0.0]\n"
                  "[[wall]]\nname = \"right\"\npoint = [1.0, 0.0]\nnormal = [-1.0, 0.0]\n"
                  "[[wall]]\nname = \"bottom\"\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n"
                  "[[wall]]\nname = \"top\"\npoint = [0.0, 1.0]\nnormal = [0.0, -1.0]\n";
  for (int g = 0; g < 4; ++g) {
    const std::string y = std::to_string(0.2 + 0.2 * g);
    t += "[[grain]]\nelements = [[0.4, " + y + ", 0.05], [0.5, " + y + ", 0.05]]\n";
  }
  return test::load(t + "[[engine]]\ntype = \"leapfrog\"\n");
}

ElementPair element_pair(int a, int b, bool touching) {
  ElementPair p;
  p.a = a;
  p.b = b;
  p.touching = touching ? 1 : 0;
  return p;
}

WallPair wall_pair(int element, int wall) {
  WallPair p;
  p.element = element;
  p.wall = wall;
  p.touching = 1;
  return p;
}

TEST(Coordination, GrainPairsCountOnceAndWallsAddToTheLoadBearingCount) {
  LoadedScene l = four_dimers();
  Scene& s = l.scene;
  ASSERT_EQ(s.grains.size(), 4u);
  ASSERT_EQ(s.elements.grain[1], 0);
  ASSERT_EQ(s.elements.grain[2], 1);
  std::vector<long long> scratch;

  // Grains 0 and 1 touch at two points (elements 0-2 and 1-3); grains 1 and 2 are a candidate pair
  // that does not touch.
  s.pairs = {element_pair(0, 2, true), element_pair(1, 3, true), element_pair(2, 4, false)};
  EXPECT_DOUBLE_EQ(coordination_number(s, scratch), 2.0 * 1 / 4);
  EXPECT_DOUBLE_EQ(load_bearing_coordination(s, scratch), 0.5);
  EXPECT_LT(load_bearing_coordination(s, scratch), kMinLoadBearingCoordination);

  // Grain 2 on the left wall with both elements (one contact), grain 3 on the left and right walls.
  s.wall_pairs = {wall_pair(4, 0), wall_pair(5, 0), wall_pair(6, 0), wall_pair(7, 1)};
  EXPECT_DOUBLE_EQ(coordination_number(s, scratch), 0.5) << "the series' column leaves walls out";
  EXPECT_DOUBLE_EQ(load_bearing_coordination(s, scratch), 0.5 + 3.0 / 4);
  EXPECT_GE(load_bearing_coordination(s, scratch), kMinLoadBearingCoordination);
}

}  // namespace
