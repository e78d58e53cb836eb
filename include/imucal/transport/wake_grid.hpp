// The daemon's shared wake-up grid. Timers that need not fire at an exact instant — serial
// reads while bytes flow, replay pacing, the snapshot poll — expire on multiples of the grid
// period of the steady clock, and the worker wakes kWorkerPhase after each grid point, once
// the io thread has pushed what it read there. Timers that expire together are served by one
// wake-up of the io thread, so each thread wakes once per period however many devices it
// serves.
//
// The period follows what the clients need: the daemon sets it to the period of the fastest
// watched stream, between one worker tick and kMaxWakeGridPeriod (nobody watching, or slower
// watchers). kMaxWakeGridPeriod is 10 ms because a longer period costs accuracy, not only
// latency: every frame of one serial read carries that read's arrival time, so a device
// stamped by arrival (WitMotion by default) delivers samples with equal times, and the
// resampler integrates only one of them. It also bounds what waits in a tty that nobody reads
// (4 KiB: 44 ms at 921,600 baud). A longer period first needs arrival times spread over
// each read.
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
inline constexpr std::chrono::milliseconds kMaxWakeGridPeriod{10};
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

// The first grid point at or after `t`.
inline std::chrono::steady_clock::time_point wake_point_at_or_after(
    std::chrono::steady_clock::time_point t) {
  using Duration = std::chrono::steady_clock::duration;
  const Duration period = wake_grid_period();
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
