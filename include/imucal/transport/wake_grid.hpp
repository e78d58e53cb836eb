// The io thread's shared wake-up grid. Timers that need not fire at an exact instant — serial
// reads while bytes flow, replay pacing, the snapshot poll — expire on multiples of
// kWakeGridPeriod of the steady clock. Timers that expire together are served by one wake-up
// of the io thread, so the io thread wakes at most 1/kWakeGridPeriod times a second however
// many devices it reads. The worker drains the rings once per tick and the filter runs on
// sample time, so waiting for a grid point costs at most one period of latency and nothing in
// accuracy.
#pragma once

#include <chrono>

namespace imucal::transport {

inline constexpr std::chrono::milliseconds kWakeGridPeriod{10};

// The first grid point at or after `t`.
inline std::chrono::steady_clock::time_point wake_point_at_or_after(
    std::chrono::steady_clock::time_point t) {
  using Duration = std::chrono::steady_clock::duration;
  constexpr Duration period = std::chrono::duration_cast<Duration>(kWakeGridPeriod);
  const Duration since_epoch = t.time_since_epoch();
  const auto periods = (since_epoch + period - Duration(1)) / period;
  return std::chrono::steady_clock::time_point(periods * period);
}

// The first grid point after `t`.
inline std::chrono::steady_clock::time_point wake_point_after(
    std::chrono::steady_clock::time_point t) {
  return wake_point_at_or_after(t + std::chrono::steady_clock::duration(1));
}

}  // namespace imucal::transport
