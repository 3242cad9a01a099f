// The decomposition's cost, bounded: a work meter the inner loops of decompose_outline charge, and
// the Douglas-Peucker simplification of densely sampled outlines before the decomposition.
//
// Work is counted in "evaluations": one point against one outline edge (distance, inside test),
// one point against one target or one circle. One evaluation costs 1-3 ns here, so the default
// budget of one outline, kDecompositionWorkBudget, is a few seconds; an assembly may spend
// kAssemblyDecompositionWorkBudget over all its entries. A decomposition whose estimate up front
// (candidate centres x vertices + one round of coverage) exceeds its budget is refused before any
// work; one that spends its budget while running is refused when it does. Either refusal is a
// DecompositionCostError the callers turn into an input error naming the entry and its keys.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "shapes/outline.hpp"

namespace clump2d {

constexpr double kDecompositionWorkBudget = 2e9;          // evaluations per outline
constexpr double kAssemblyDecompositionWorkBudget = 4e10;  // evaluations per assembly, all entries

// Outlines with more vertices than this are simplified first (Douglas-Peucker at
// kSimplifyFractionOfFidelity of the fidelity, the decomposition then aiming at the rest of it),
// so that the Hausdorff bound still holds against the outline as given: H(clump, outline) <=
// H(clump, simplified) + H(simplified, outline). The library's and the example outlines (<= 140
// vertices) are decomposed as they are.
constexpr std::size_t kSimplifyAboveVertices = 1000;
constexpr double kSimplifyFractionOfFidelity = 0.2;

class DecompositionCostError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class WorkMeter {
 public:
  explicit WorkMeter(double budget) : budget_(budget) {}
  // Charges n evaluations of `stage`; throws DecompositionCostError once the budget is spent.
  void charge(double n, const char* stage) {
    used_ += n;
    if (used_ > budget_) spent(stage);
  }
  double used() const { return used_; }
  double budget() const { return budget_; }

 private:
  [[noreturn]] void spent(const char* stage) const;
  double used_ = 0.0, budget_;
};

// The ring with every vertex whose removal moves the outline by at most `epsilon` removed
// (Douglas-Peucker on the closed ring, anchored at vertex 0 and the vertex farthest from it; each
// removed vertex lies within epsilon of the kept chord that replaces it, and each chord within
// epsilon of the chain it replaces, so the two rings are within epsilon in Hausdorff distance).
// `deviation` (optional): the largest distance of a removed vertex from its chord.
std::vector<Point> simplify_ring(const std::vector<Point>& ring, double epsilon, double* deviation = nullptr);

// Evaluations the candidate generation and one coverage round need for a ring of unit equivalent
// diameter at this tolerance (see decompose_outline): what is spent before anything can be cut.
double decomposition_work_estimate(const std::vector<Point>& unit_ring, double tolerance, double min_radius);

// The refusal's sentence: `estimate` > 0 for a refusal up front, 0 for a budget spent in `stage`.
std::string decomposition_cost_reason(double estimate, double budget, const std::string& stage, double tolerance,
                                      double min_radius, std::size_t vertices);

}  // namespace clump2d
