// The run's progress display on stderr.
#pragma once

#include <chrono>
#include <limits>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "protocols/protocol.hpp"

namespace clump2d {

// The progress display: a bar on a terminal, plain lines otherwise (every `interval` steps, or
// every 10 % of the step cap). With a protocol the figure is the stage's progress toward its
// target (its criterion: a stress, a strain, an unbalanced ratio) and the ETA is that stage's,
// extrapolated from its own progress since it began; the step cap is only a cap. Every stage
// change is printed on a line of its own.
class Progress {
 public:
  // first: the run's first step; mode 1 bar, 0 plain lines, -1 bar on a terminal; interval: steps
  // between plain lines (0: every tenth of the stage's progress, or of the step cap).
  Progress(const Scene& s, long long first, int mode, long long interval, bool quiet);
  void update();  // after every step
  void finish();

 private:
  void stage_changed(std::chrono::steady_clock::time_point now);

  const Scene& scene_;
  std::vector<const Protocol*> protocols_;  // the listed protocols, found once (stage names)
  const Protocol* protocol_ = nullptr;      // the one that runs stages (their progress), if any
  long long first_, total_;
  bool bar_;
  long long interval_;
  bool quiet_;
  std::string stage_;
  bool explicit_interval_ = false;
  double next_tenth_ = 0.1;  // plain lines without an interval: the next tenth of the stage to print at
  double stage_start_fraction_ = std::numeric_limits<double>::quiet_NaN();
  std::chrono::steady_clock::time_point start_, last_, stage_start_;
};

}  // namespace clump2d
