#include "io/pacing_clock.hpp"

#include <cmath>
#include <limits>

namespace imucal::io {

std::int64_t PacingClock::due(std::int64_t raw_ns) noexcept {
  if (!started_) {
    started_ = true;
    pass_first_due_ns_ = due_ns_;
  } else {
    std::int64_t step;
    if (__builtin_sub_overflow(raw_ns, last_raw_ns_, &step)) step = 0;
    if (step < 0 || step > max_gap_ns_) step = 0;
    if (step > 0) ++pass_steps_;
    if (__builtin_add_overflow(due_ns_, step, &due_ns_)) due_ns_ = std::numeric_limits<std::int64_t>::max();
  }
  last_raw_ns_ = raw_ns;
  return due_ns_;
}

void PacingClock::restart(std::chrono::nanoseconds fallback_step) noexcept {
  const std::int64_t span = due_ns_ - pass_first_due_ns_;
  std::int64_t step = fallback_step.count();
  if (pass_steps_ > 0 && span > 0) {
    step = span / static_cast<std::int64_t>(pass_steps_);
    if (step < 1) step = 1;
  }
  if (__builtin_add_overflow(due_ns_, step, &due_ns_)) due_ns_ = std::numeric_limits<std::int64_t>::max();
  started_ = false;
  pass_steps_ = 0;
}

std::chrono::nanoseconds PacingClock::scaled(std::int64_t due_ns, double speed) noexcept {
  if (speed == 1.0) return std::chrono::nanoseconds(due_ns);
  const double t = static_cast<double>(due_ns) / speed;
  if (!(t < 9.2e18)) return std::chrono::nanoseconds(std::numeric_limits<std::int64_t>::max());
  return std::chrono::nanoseconds(std::llround(t));
}

}  // namespace imucal::io
