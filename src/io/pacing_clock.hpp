// Turns the times of a capture (arrival or sample times, any origin) into due times since the
// start of play, for the replay transport and `imucal emulate`: monotonic, however the
// capture's clock behaves. A step back (a device rebooting) continues from the last due time;
// a step forward beyond `max_gap` counts as a discontinuity and is not waited for. restart()
// continues after the end of a pass by one mean step, so that looping keeps the rhythm.
//
// Pure arithmetic on integer nanoseconds: no clock is read here (the caller compares due times
// with its own), never throws, never allocates. Not thread-safe.
#pragma once

#include <chrono>
#include <cstdint>

namespace imucal::io {

class PacingClock {
 public:
  explicit PacingClock(std::chrono::nanoseconds max_gap = std::chrono::seconds(10))
      : max_gap_ns_(max_gap.count()) {}

  // Due time (capture ns since the start of play) of an event at capture time raw_ns.
  std::int64_t due(std::int64_t raw_ns) noexcept;
  // The due time of the last event (0 before any).
  std::int64_t last_due() const noexcept { return due_ns_; }
  // Continues a new pass at last_due() + the mean step of the pass (or `fallback_step`).
  void restart(std::chrono::nanoseconds fallback_step = std::chrono::milliseconds(10)) noexcept;

  // Due time in the caller's time for a speed factor (> 0): due / speed.
  static std::chrono::nanoseconds scaled(std::int64_t due_ns, double speed) noexcept;

 private:
  std::int64_t max_gap_ns_;
  bool started_ = false;
  std::int64_t last_raw_ns_ = 0;
  std::int64_t due_ns_ = 0;
  std::int64_t pass_first_due_ns_ = 0;
  std::uint64_t pass_steps_ = 0;
};

}  // namespace imucal::io
