// `clump2d bench speed` (bench_speed_command.cpp) and `clump2d bench accuracy`
// (bench_accuracy_command.cpp): figures printed and written, never asserted.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace clump2d {

void register_bench_command(CLI::App& app);
void register_bench_accuracy(CLI::App& bench);

// Shared by both: process CPU time (s), peak resident set (MiB), "commit date" provenance.
double bench_cpu_seconds();
double bench_peak_rss_mib();
std::string bench_provenance();
int bench_set_threads(int n);  // omp_set_num_threads when built with OpenMP; returns the count in force

}  // namespace clump2d
