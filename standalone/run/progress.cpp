#include "run/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace clump2d {

Progress::Progress(const Scene& s, long long first, int mode, long long interval, bool quiet)
    : scene_(s), first_(first), total_(s.max_steps), bar_(mode == 1 || (mode < 0 && ::isatty(STDERR_FILENO))),
      interval_(interval), quiet_(quiet) {
  start_ = stage_start_ = last_ = std::chrono::steady_clock::now();
  explicit_interval_ = interval_ > 0;
  if (interval_ <= 0) interval_ = std::max<long long>(1, total_ / 10);
  protocols_ = protocols_of(s);
  for (const Protocol* p : protocols_)
    if (p->stage_progress().staged) protocol_ = p;
  stage_ = current_stage(protocols_).name;
}

void Progress::update() {
  if (quiet_) return;
  const Scene& s = scene_;
  const auto now = std::chrono::steady_clock::now();
  if (current_stage(protocols_).name != stage_) stage_changed(now);
  const long long done = s.step - first_;
  const bool last = done >= total_ || s.stop_requested;
  if (bar_ && std::chrono::duration<double>(now - last_).count() < 0.2 && !last) return;
  Protocol::StageProgress p;
  if (!bar_) {
    // Plain lines: every `interval` steps when one is set; else at every tenth of the stage's
    // progress (looked at every 100 steps), or of the step cap without a protocol's measure.
    if (explicit_interval_ || !protocol_) {
      if (done % interval_ != 0 && !last) return;
      if (protocol_) p = protocol_->stage_progress();
    } else {
      if (done % 100 != 0 && !last) return;
      p = protocol_->stage_progress();
      const bool measured = !std::isnan(p.fraction);
      if (measured && p.fraction < next_tenth_ && !last) return;
      if (!measured && done % interval_ != 0 && !last) return;
      if (measured) next_tenth_ = std::floor(p.fraction * 10.0 + 1e-9) / 10.0 + 0.1;
    }
  } else if (protocol_) {
    p = protocol_->stage_progress();
  }
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  double frac, eta;
  std::string what;
  if (!std::isnan(p.fraction) && std::isnan(stage_start_fraction_)) {
    stage_start_fraction_ = p.fraction;  // the stage's first reading (or this process's, resumed)
    stage_start_ = now;
  }
  if (!std::isnan(p.fraction)) {
    frac = p.fraction;
    const double in_stage = std::chrono::duration<double>(now - stage_start_).count();
    const double gained = frac - stage_start_fraction_;
    eta = frac >= 1.0 ? 0.0 : gained > 0.0 ? in_stage * (1.0 - frac) / gained : std::numeric_limits<double>::quiet_NaN();
    what = "stage " + stage_ + ": " + p.measure;
  } else {
    frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
    eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
    what = "stage " + stage_ + ", step cap " + std::to_string(total_);
  }
  char eta_text[32];
  if (std::isnan(eta)) std::snprintf(eta_text, sizeof eta_text, "-");
  else std::snprintf(eta_text, sizeof eta_text, "%.0f s", eta);
  const char* eta_of = std::isnan(p.fraction) ? "ETA" : "stage ETA";
  if (bar_) {
    const int width = 30, filled = static_cast<int>(frac * width);
    std::fprintf(stderr, "\r[%s%s] %5.1f%% %s | step %lld | %s %s   ", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), 100 * frac, what.c_str(), done, eta_of, eta_text);
  } else {
    std::fprintf(stderr, "step %lld, %s (%.0f%%), elapsed %.1f s, %s %s\n", done, what.c_str(), 100 * frac, elapsed,
                 eta_of, eta_text);
  }
}

void Progress::finish() {
  if (bar_ && !quiet_) std::fprintf(stderr, "\n");
}

void Progress::stage_changed(std::chrono::steady_clock::time_point now) {
  std::string why;
  if (protocol_) why = protocol_->stage_progress().last_end;
  const std::string next(current_stage(protocols_).name);
  std::fprintf(stderr, "%sclump2d: stage %s ended%s%s; stage %s begins at step %lld\n", bar_ ? "\n" : "",
               stage_.c_str(), why.empty() ? "" : ": ", why.c_str(), next.c_str(), static_cast<long long>(scene_.step));
  stage_ = next;
  stage_start_ = now;
  stage_start_fraction_ = std::numeric_limits<double>::quiet_NaN();
  next_tenth_ = 0.1;
}

}  // namespace clump2d
