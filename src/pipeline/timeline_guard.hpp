// Keeps one device's timeline when its clock misbehaves, before the samples reach the
// resampler. A sample more than kJump_s away from the timeline (ahead or behind) is held, not
// adopted:
// - when the next sample is back on the timeline, the held ones were outliers (one corrupt
//   time stamp 1e6 s ahead), and they are dropped and counted;
// - when kConfirmSamples in a row agree on a new timeline, it is real: ahead, a pause of the
//   device, passed on as it is (the resampler sees a gap); behind, a clock restart (an
//   autopilot rebooted, a CSV whose time starts at 0 again), re-anchored so that its times
//   continue kJump_s after the last time before it, and counted. The held samples are then
//   passed on, none lost.
// Fixed storage; not thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "core/imu_sample.hpp"

namespace imucal {

struct TimelineCounters {
  std::uint64_t time_outliers = 0;   // samples dropped: their time was off a timeline that went on
  std::uint64_t clock_restarts = 0;  // the device's clock went back, and the timeline was re-anchored
};

class TimelineGuard {
 public:
  static constexpr int kConfirmSamples = 5;
  static constexpr double kJump_s = 1.0;

  // The samples to pass on now, in order (empty while a sample is held); valid until the next
  // call.
  std::span<const ImuSample> feed(const ImuSample& sample);
  // End of input: samples still held never found their timeline, and count as outliers.
  void finish();
  const TimelineCounters& counters() const { return counters_; }

 private:
  bool started_ = false;
  std::int64_t last_ns_ = 0;    // the latest time on the timeline, in the device's clock
  std::int64_t offset_ns_ = 0;  // added to every time passed on (re-anchoring)
  std::array<ImuSample, kConfirmSamples> held_{};
  int held_count_ = 0;
  std::int64_t held_last_ns_ = 0;
  ImuSample out_{};
  TimelineCounters counters_;
};

}  // namespace imucal
