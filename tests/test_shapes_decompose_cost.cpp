// The decomposition's cost is bounded (standalone/shapes/decompose_cost.*, decompose.cpp):
//   - Douglas-Peucker keeps every removed vertex within epsilon of the simplified ring;
//   - an outline of 1e5 vertices (the reader's limit) decomposes in seconds, simplified, with the
//     Hausdorff bound held against the outline as given;
//   - a 2000-vertex star at fidelity 0.005 (the 120 s hang) is refused up front, at once;
//   - a decomposition whose estimate passes but whose loops spend the budget is refused when it
//     does, with the stage named.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <string>

#include "shapes/decompose.hpp"
#include "shapes/outline.hpp"

namespace clump2d {
namespace {

std::vector<Point> circle(int n, double radius) {
  std::vector<Point> ring;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * std::numbers::pi * k / n;
    ring.push_back({radius * std::cos(a), radius * std::sin(a)});
  }
  return ring;
}

std::vector<Point> star(int n, double outer, double inner) {
  std::vector<Point> ring;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * std::numbers::pi * k / n, r = k % 2 == 0 ? outer : inner;
    ring.push_back({r * std::cos(a), r * std::sin(a)});
  }
  return ring;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(DecomposeCost, SimplificationStaysWithinEpsilon) {
  const std::vector<Point> ring = circle(100000, 0.5);
  double deviation = 0.0;
  const double eps = 0.2 * 0.02;
  const std::vector<Point> simple = simplify_ring(ring, eps, &deviation);
  EXPECT_LT(simple.size(), 200u);
  EXPECT_LE(deviation, eps);
  double worst = 0.0;
  for (std::size_t k = 0; k < ring.size(); k += 97) worst = std::max(worst, distance_to_ring(simple, ring[k]));
  EXPECT_LE(worst, eps * (1 + 1e-12));
  // A ring with nothing to remove stays as it is.
  EXPECT_EQ(simplify_ring(star(40, 0.6, 0.3), eps).size(), 40u);
}

TEST(DecomposeCost, AnOutlineOfTheVertexLimitDecomposesInSeconds) {
  const std::vector<Point> ring = circle(100000, 0.01);  // m
  DecompositionOptions opt;  // fidelity 0.02 (the default)
  const auto t0 = std::chrono::steady_clock::now();
  const Decomposition d = decompose_outline(ring, opt);
  const double s = seconds_since(t0);
  EXPECT_GT(d.report.simplified_vertices, 0);
  EXPECT_LT(d.report.simplified_vertices, 200);
  EXPECT_TRUE(d.report.tolerance_met) << "Hausdorff " << d.report.hausdorff;
  // Measured against the outline as given (1e5 vertices), not the simplified one.
  const double deq = 0.02;
  EXPECT_LE(clump_hausdorff(ring, d.circles, 2e-3 * deq) / deq, opt.tolerance * 1.05);
  EXPECT_LT(s, 20.0) << "took " << s << " s (it took more than 120 s before the bound)";
  std::printf("1e5-vertex circle: %d vertices decomposed, %d circles, H %.4f, %.3g evaluations, %.2f s\n",
              d.report.simplified_vertices, d.report.circles, d.report.hausdorff, d.report.work, s);
}

TEST(DecomposeCost, AStarBeyondTheBudgetIsRefusedUpFront) {
  DecompositionOptions opt;
  opt.tolerance = 0.005;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    decompose_outline(star(2000, 0.01, 0.006), opt);
    ADD_FAILURE() << "decomposed";
  } catch (const DecompositionCostError& e) {
    const std::string why = e.what();
    EXPECT_NE(why.find("needs an estimated"), std::string::npos) << why;
    EXPECT_NE(why.find("2000 vertices at fidelity 0.005"), std::string::npos) << why;
  }
  EXPECT_LT(seconds_since(t0), 2.0) << "the refusal must come before the work";
}

TEST(DecomposeCost, ABudgetSpentWhileRunningIsRefusedThen) {
  // A library polygon at fidelity 0.005: its Hausdorff rounds (not in the estimate) spend more
  // than the estimate; a budget between the two passes up front and runs out in the loops.
  const Outline o = read_outline(std::string(CLUMP2D_SOURCE_DIR) + "/cases/shapes/g01_high.csv");
  DecompositionOptions opt;
  opt.tolerance = 0.005;
  const double estimate = decomposition_estimate(o.vertices, opt);
  const double spent = decompose_outline(o.vertices, opt).report.work;
  ASSERT_GT(spent, 1.2 * estimate) << "no room between the estimate and the work";
  opt.work_budget = 0.5 * (estimate + spent);
  try {
    decompose_outline(o.vertices, opt);
    ADD_FAILURE() << "decomposed within " << opt.work_budget << " evaluations";
  } catch (const DecompositionCostError& e) {
    EXPECT_NE(std::string(e.what()).find("spent in"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace clump2d
