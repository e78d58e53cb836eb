// The worker thread: serves the ticks of rate_hz on absolute deadlines, draining every device's
// ring into its pipeline and publishing snapshots. It wakes once per tick, or — in the daemon
// (follow_wake_grid) — kWorkerPhase after each point of the io thread's wake grid
// (transport/wake_grid.hpp), serving every tick that ended since: the pipelines align the
// sensors on sample time, so which wake-up serves a tick changes nothing in what they compute.
// Counts overruns (wake-ups whose work ended past the next deadline) and jitter (wake-up
// lateness).
//
// Threading: start/stop/add/remove/stats are called from the io thread; the worker thread only
// takes the device list under a mutex it try-locks, so the io thread never delays a tick by
// more than one device hand-over. Never throws from the thread; a device whose processing throws
// is logged and dropped.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "daemon/device_channel.hpp"

namespace imucal::daemon {

struct WorkerStats {
  double rate_hz = 0.0;         // measured tick rate since start (ticks served per second)
  double target_rate_hz = 0.0;
  std::uint64_t ticks = 0;
  double wake_rate_hz = 0.0;    // measured wake-ups per second since start
  std::uint64_t wakes = 0;
  std::uint64_t overruns = 0;   // wake-ups that ended past the next deadline
  double jitter_p50_us = 0.0;   // wake-up lateness percentiles since start
  double jitter_p99_us = 0.0;   // (the histogram ends at 20 ms: a p99 there reads 19,999)
  double jitter_max_us = 0.0;   // the largest lateness, unbounded
};

class Worker {
 public:
  // The worker thread's name, as /proc/PID/task/TID/comm shows it.
  static constexpr const char* kThreadName = "imucal-worker";

  explicit Worker(double rate_hz);
  ~Worker();
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  // Called on the worker thread after every tick with whether it met its deadline (the
  // service watchdog is fed from here). Set before start().
  void set_tick_observer(std::function<void(bool deadline_met)> observer);
  // Wake on the io thread's wake grid instead of once per tick. Set before start().
  void follow_wake_grid() { follow_wake_grid_ = true; }

  void start();
  void stop();  // joins; devices stay attached

  // The worker runs `channel` from its next tick on / stops running the named one. A removed
  // channel is no longer touched by the worker once the next tick began (remove waits for it).
  void add(std::shared_ptr<DeviceChannel> channel);
  void remove(const std::string& name);

  WorkerStats stats() const;
  double rate_hz() const { return rate_hz_; }

  // One tick's work without the clock, for tests and for stop(): drains and publishes
  // (always, when `force_publish`).
  void run_once(bool force_publish = false);

 private:
  void loop();
  void take_device_changes();
  void record_jitter(std::chrono::nanoseconds late);
  std::chrono::steady_clock::time_point deadline_after(
      std::chrono::steady_clock::time_point previous) const;

  const double rate_hz_;
  const std::chrono::nanoseconds period_;
  std::function<void(bool)> tick_observer_;
  bool follow_wake_grid_ = false;

  std::mutex changes_mutex_;
  std::vector<std::shared_ptr<DeviceChannel>> wanted_;  // io thread's view
  std::atomic<bool> changes_pending_{false};
  std::atomic<std::uint64_t> generation_{0};  // ticks that took the device list
  std::vector<std::shared_ptr<DeviceChannel>> running_;  // worker thread's view

  std::thread thread_;
  std::atomic<bool> stop_requested_{false};
  std::chrono::steady_clock::time_point started_{};
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::uint64_t> wakes_{0};
  std::atomic<std::uint64_t> overruns_{0};
  static constexpr std::size_t kJitterBuckets = 20000;  // 1 µs each; the last is "or more"
  std::unique_ptr<std::array<std::atomic<std::uint32_t>, kJitterBuckets>> jitter_us_;
  std::atomic<std::int64_t> jitter_max_ns_{0};  // not bounded by the buckets
};

}  // namespace imucal::daemon
