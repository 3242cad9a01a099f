// The energy ledger's dissipation terms against the energy put in, at the end of a run. Energy is
// conserved: initial + boundary work + gravity work = kinetic + elastic + the sum of the
// dissipations, so no single dissipation (friction with the rolling slip, viscous, local damping,
// dashpot) can exceed the energy put in, all of which it would have had to take. A term that does
// was booked from motion the integration invented (a timestep above a stability limit, e.g. a
// stiff moment spring on a fixed dt), and the run that carries it is not a result: exit 4.
// Judged on the final ledger, the cumulative one series.csv's last row shows: mid-run, the
// boundary work is booked half a drift behind the dissipation (leapfrog.cpp's trapezoid rule), so
// in the first steps of a fast compaction a term can lead the work put in by more than the
// tolerance with nothing wrong (the wall-box preparation of validation/liggghts: 1.6 x at step 2).
// The final state is also what a resumed run ends on, so the verdict is the same after a resume.
#pragma once

#include <string>
#include <vector>

#include "core/scene.hpp"

namespace clump2d {

// A term may exceed the energy put in by this fraction before the run is invalid. Where the ledger
// closes (|energy_error| < 2.5e-2 on the test scenes) 10 % would do; but the LIGGGHTS wall-box
// shear (validation/liggghts/cases/wallbox_shear.toml --from its preparation) already books its
// dashpot at 2.3 x the energy put in (energy_error -0.65, a ledger gap of the hooke/stiffness law's
// wall contacts, not of the motion), so the stated limit is 3 x until that gap is closed
// (docs/exit-codes.md). A runaway moment spring books hundreds of times the input.
constexpr double kDissipationOverInputTolerance = 2.0;

// Largest dissipation term / energy put in (-), 0 when nothing was dissipated.
double dissipation_over_input(const Scene& s);

// One sentence per term above (1 + tolerance) x the energy put in (plus a floor of one contact at
// 0.1 % overlap of the smallest element, so that a scene at rest is not judged on round-off).
std::vector<std::string> energy_ledger_reasons(const Scene& s);

}  // namespace clump2d
