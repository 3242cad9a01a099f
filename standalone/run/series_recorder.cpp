#include "run/series_recorder.hpp"

#include "protocols/observables.hpp"
#include "run/run_guards.hpp"

namespace clump2d {

namespace {
SeriesRowValues take(const Scene& s, std::vector<long long>& scratch) {
  const Observation o = observe(s, scratch);
  return series_row_values(s, o, energy_error(s, o.kinetic));
}
}  // namespace

void SeriesRecorder::write(const SeriesRowValues& v) {
  file_.write(format_series_row(v));
  rows_.push_back({v.step, v.o.eps_a, v.o.eps_v, v.o.sin_phi, v.stage});
}

void SeriesRecorder::record(const Scene& s) { write(take(s, scratch_)); }

void SeriesRecorder::hold_first_row(const Scene& s) { held_ = take(s, scratch_); }

void SeriesRecorder::complete_first_row(const Scene& s) {
  if (!held_) return;
  // The step's contact law ran on the loaded positions (forces come before the integration), so
  // its virial, wall forces and net grain forces are the loaded configuration's. Kinematics,
  // strains, clock, coordination (the loaded contacts) and the energy ledger stay the state's.
  const Observation after = observe(s, scratch_);
  Observation& o = held_->o;
  o.sxx = after.sxx;
  o.syy = after.syy;
  o.sxy = after.sxy;
  o.p = after.p;
  o.q = after.q;
  o.sin_phi = after.sin_phi;
  o.sxx_wall = after.sxx_wall;
  o.syy_wall = after.syy_wall;
  o.unbalanced = after.unbalanced;
  held_->max_overlap_ratio = s.max_overlap_ratio;
  write(*held_);
  held_.reset();
}

void SeriesRecorder::release_first_row() {
  if (!held_) return;
  write(*held_);
  held_.reset();
}

}  // namespace clump2d
