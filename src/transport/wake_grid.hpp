// The daemon's shared wake-up grid. Timers that need not fire at an exact instant — serial
// reads while bytes flow, replay pacing, the snapshot poll — expire on multiples of the grid
// period of the steady clock, and the worker wakes kWorkerPhase after each grid point, once
// the io thread has pushed what it read there. Timers that expire together are served by one
// wake-up of the io thread, so each thread wakes once per period however many devices it
// serves.
//
// The period follows what the clients need: the daemon sets it to the period of the fastest
// watched stream, between one worker tick and kMaxWakeGridPeriod (nobody watching, or slower
// watchers). The filter runs on sample time and the serial readers spread each read's arrival
// times over the interval it covers, so a longer period costs latency only, not accuracy.
// kMaxWakeGridPeriod keeps what waits in the rings small (4,096 samples by default: 4 s at
// 1 kHz); a serial line too fast for its tty buffer at the period is read every
// kWakeGridPeriod instead (serial_reader.hpp).
//
// Threading: the period is set on the io thread and read by the io thread and the worker.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>

namespace imucal::transport {

// The period outside a daemon (tools, tests) and the longest one the daemon sets.
inline constexpr std::chrono::milliseconds kWakeGridPeriod{10};
inline constexpr std::chrono::milliseconds kMaxWakeGridPeriod{50};
// How long after a grid point the worker wakes.
inline constexpr std::chrono::microseconds kWorkerPhase{1000};

namespace detail {
inline std::atomic<std::int64_t>& wake_grid_period_ns() {
  static std::atomic<std::int64_t> period{
      std::chrono::duration_cast<std::chrono::nanoseconds>(kWakeGridPeriod).count()};
  return period;
}
}  // namespace detail

inline std::chrono::steady_clock::duration wake_grid_period() {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::nanoseconds(detail::wake_grid_period_ns().load(std::memory_order_relaxed)));
}

// Clamped to [1 ms, kMaxWakeGridPeriod].
inline void set_wake_grid_period(std::chrono::nanoseconds period) {
  const auto clamped = std::clamp<std::chrono::nanoseconds>(
      period, std::chrono::milliseconds(1), kMaxWakeGridPeriod);
  detail::wake_grid_period_ns().store(clamped.count(), std::memory_order_relaxed);
}

// The first point at or after `t` of the grid with `period` (by default the daemon's).
inline std::chrono::steady_clock::time_point wake_point_at_or_after(
    std::chrono::steady_clock::time_point t,
    std::chrono::steady_clock::duration period = wake_grid_period()) {
  using Duration = std::chrono::steady_clock::duration;
  const Duration since_epoch = t.time_since_epoch();
  const auto periods = (since_epoch + period - Duration(1)) / period;
  return std::chrono::steady_clock::time_point(periods * period);
}

// The first point after `t` of the grid with `period` (by default the daemon's).
inline std::chrono::steady_clock::time_point wake_point_after(
    std::chrono::steady_clock::time_point t,
    std::chrono::steady_clock::duration period = wake_grid_period()) {
  return wake_point_at_or_after(t + std::chrono::steady_clock::duration(1), period);
}

}  // namespace imucal::transport
