// The outputs of `clump2d compare` (compare_command.cpp runs the comparison): runs.csv,
// pairs.csv, groups.csv, curves.csv, compare.json, the plots, compare.md and the console summary
// (validation/README_compare.md describes them).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/compare_curves.hpp"

namespace clump2d::compare {

struct CompareArgs {
  std::vector<std::string> runs;
  std::string tolerance, out = "compare", python = "/usr/bin/python3.11", plot_script;
  bool reference = false, no_plot = false, ensembles = false, allow_invalid = false;
  double max_strain = 0.0;
  long long points = 0;  // --points; 0 = not given (the tolerance file's or the default)
  bool points_given = false;
};

// The scalar keys of a run and of an ensemble's members, in table order.
inline const char* const scalar_keys[] = {"sin_phi_max", "phi_max_deg", "eps_a_at_peak", "dilation", "phi_residual_deg"};

// "pass", "fail", "info" (a run pair when ensembles carry the verdict) or "not checked".
std::string verdict(const Pair& p);
// The keys that failed, space-separated.
std::string failed_keys(const Pair& p);

void write_tables(const std::filesystem::path& out, const Settings& set, const std::vector<Run>& runs,
                  const std::vector<Scalars>& own, const std::vector<Group>& groups, const std::vector<Pair>& pairs,
                  bool ensembles, const std::vector<double>& grid);
nlohmann::ordered_json comparison_json(const CompareArgs& args, const Settings& set, const Tolerances& tol,
                                       const std::vector<Run>& runs, const std::vector<Scalars>& own,
                                       const std::vector<Group>& groups, const std::vector<Pair>& pairs, bool ensembles,
                                       const std::vector<std::string>& warnings, double glo, double ghi, bool all_pass);
bool plot_comparison(const CompareArgs& args, const std::filesystem::path& out, const nlohmann::ordered_json& j);
void write_markdown(const std::filesystem::path& out, const CompareArgs& args, const Settings& set, const Tolerances& tol,
                    const std::vector<Run>& runs, const std::vector<Scalars>& own, const std::vector<Group>& groups,
                    const std::vector<Pair>& pairs, bool ensembles, const std::vector<std::string>& warnings, double glo,
                    double ghi, bool all_pass, bool plotted);
void print_summary(const std::filesystem::path& out, const Tolerances& tol, const std::vector<Run>& runs,
                   const std::vector<Group>& groups, const std::vector<Pair>& pairs, bool ensembles, double glo,
                   double ghi, bool all_pass);

}  // namespace clump2d::compare
