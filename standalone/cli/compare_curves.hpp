// The curve comparison behind `clump2d compare` (compare_command.cpp): runs read from their
// series.csv / summary.json, resampled on a common eps_a grid, scalar metrics (peak, dilation,
// residual), pair differences and their checks against a tolerance file.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace clump2d::compare {

constexpr double kRad2Deg = 180.0 / M_PI;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The shear stage of one run: eps_a (compression positive, from the start of shear), sin(phi_mob)
// and eps_v (dilation positive), sorted by eps_a.
struct Curve {
  std::vector<double> x, s, v;
};

struct Run {
  std::string dir, name, label, scene;
  Curve c;
  bool valid = true;            // summary.json "valid" (absent: written before it existed, or another engine)
  std::string invalid_reasons;  // "; "-joined
  double sigma0_pa = kNaN;      // summary.json "sigma0_Pa": the confining stress sigma3 (Pa); NaN = not recorded
  std::string boundary;         // summary.json "boundary": periodic, walls, circular; "" = not recorded
};

// The grid's size bound, for the tolerance file's compare.points and --points alike: the grid and
// each ensemble's mean and sd curves are allocated at this size (8 bytes a value, a few vectors per
// engine label), and 10^6 points already resolve any series' rows.
constexpr long long kMinGridPoints = 3, kMaxGridPoints = 1000000;

// Settings of the comparison ([compare] table of the tolerance file, some also on the command line).
struct Settings {
  int points = 201;                 // grid points on the common eps_a range
  double dilation_strain = 0.18;    // eps_a of the dilation value (paper Tables 3, 5)
  double residual_window = 0.02;    // residual = mean sin(phi) over the last this much eps_a
  double band_sigma = 2.0;          // ensemble band = mean +- band_sigma * sd
  double max_strain = std::numeric_limits<double>::infinity();  // compare up to this eps_a at most
};

// Tolerance keys: name -> (metric it bounds, doc). Absolute bounds on |B - A| unless said.
struct TolKey {
  const char* key;
  const char* metric;
  const char* doc;
};
inline constexpr TolKey kTolKeys[] = {
    {"peak_sin_phi", "d_sin_phi_peak", "abs(delta peak sin(phi))"},
    {"peak_phi_deg", "d_phi_max_deg", "abs(delta peak phi) in degrees"},
    {"eps_a_at_peak", "d_eps_a_at_peak", "abs(delta eps_a at the peak)"},
    {"rms_sin_phi", "rms_d_sin_phi", "RMS of delta sin(phi) on the grid"},
    {"max_sin_phi", "max_abs_d_sin_phi", "max abs(delta sin(phi)) on the grid"},
    {"dilation", "d_dilation", "abs(delta eps_v) at dilation_strain (or the largest common eps_a)"},
    {"rms_eps_v", "rms_d_eps_v", "RMS of delta eps_v on the grid"},
    {"max_eps_v", "max_abs_d_eps_v", "max abs(delta eps_v) on the grid"},
    {"residual_phi_deg", "d_phi_residual_deg", "abs(delta residual phi) in degrees"},
    {"band_fraction_sin_phi", "inside_band_sin_phi",
     "ensembles: least fraction of grid points where abs(delta mean sin(phi)) <= the band (a lower bound)"},
    {"band_fraction_eps_v", "inside_band_eps_v", "ensembles: same for eps_v (a lower bound)"},
};
inline constexpr const char* kCompareKeys[] = {"points", "dilation_strain", "residual_window", "band_sigma", "max_strain"};

struct Tolerances {
  std::vector<std::pair<std::string, double>> limits;  // in file order of kTolKeys
  bool given = false;
};

// Scalars of one curve on the range [lo, hi].
struct Scalars {
  double sin_phi_max = kNaN, eps_a_at_peak = kNaN, phi_max_deg = kNaN, dilation = kNaN, phi_residual_deg = kNaN;
};

struct Check {
  std::string key;
  double value, limit;
  bool pass;
};

struct Pair {
  std::string kind, a, b;  // kind: "run" or "ensemble"
  bool judged = false;
  double lo = 0, hi = 0, dil_strain = 0;
  std::vector<std::pair<std::string, double>> metrics;
  std::vector<Check> checks;
  bool pass() const {
    for (const Check& c : checks)
      if (!c.pass) return false;
    return true;
  }
  double metric(const std::string& k) const {
    for (const auto& [n, v] : metrics)
      if (n == k) return v;
    return kNaN;
  }
};

// The ensemble of one label on the global grid.
struct Group {
  std::string label;
  std::vector<std::size_t> members;
  Curve mean;                            // on the grid
  std::vector<double> sd_s, sd_v;        // sample sd per grid point (0 for one member)
  std::map<std::string, double> sd;      // sd of the member scalars (same keys as the pair metrics' base names)
  std::map<std::string, double> avg;     // mean of the member scalars
};

// "integer in [3, 1000000]": the reason of a refused grid size.
std::string grid_points_bound();
// Reads the [compare] and [tolerance] tables of a tolerance file into set and tol (InputError
// naming the file and key on a bad one).
void read_tolerance_file(const std::string& path, Settings& set, Tolerances& tol);
// The (eps_a, sin_phi, eps_v) of a series file's rows with stage "shear" (rows with a nan or inf
// there skipped), in file order. InputError naming the file (and line) when the file is cut
// mid-row (no final end of line), a row has another field count than the header, or a value is
// not a number.
std::vector<std::array<double, 3>> read_shear_rows(const std::string& path);
// One run directory (or DIR:LABEL): its shear-stage curve, name, engine label and scene.
Run load_run(const std::string& spec);
// One line per test condition in which the runs differ (sigma3, boundary), naming each run's value:
// their curves are then not the same test, whatever the comparison says. Runs that do not record a
// condition are named as such but alone never cause a warning. Empty when they agree.
std::vector<std::string> condition_warnings(const std::vector<Run>& runs);
// Linear interpolation of field f of c at eps_a = x (held constant beyond the ends).
double interp(const Curve& c, const std::vector<double>& f, double x);
Scalars scalars(const Curve& c, double lo, double hi, double dil_strain, double window);
double dilation_strain_for(const Settings& set, double hi);
// Differences B - A on [lo, hi].
Pair compare_curves(const Curve& A, const Curve& B, const Settings& set, double lo, double hi);
// Checks of a pair against the tolerances; widen(metric) is added to the limit (ensembles: the band).
void judge(Pair& p, const Tolerances& tol, const std::map<std::string, double>& widen);
// Number formats of the tables: fmt gives "" for NaN, md_num "–".
std::string fmt(double x, const char* f = "%.6g");
std::string md_num(double x, const char* f = "%.4g");

}  // namespace clump2d::compare
