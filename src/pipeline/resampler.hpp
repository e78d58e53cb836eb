// Puts samples that arrive at their own rates (gyro at 1 kHz, mag at 20–100 Hz, …) onto the
// worker's tick grid (default 200 Hz). Per tick: the gyro averaged over the tick, weighted by
// each sample's own interval (a gyro sample at t covers (t_prev, t]); the latest accelerometer
// and magnetometer samples with their age, and the latest temperature. Ticks with no gyro
// sample are not emitted (slower inputs simply give fewer ticks). Gaps, and samples whose own
// sensor's time goes backwards, are detected and counted, never filled with invented data.
// Allocation-free; not thread-safe.
#pragma once

#include <cstdint>
#include <optional>

#include "core/imu_sample.hpp"
#include "core/tick.hpp"

namespace imucal {

struct ResamplerCounters {
  std::uint64_t samples = 0;
  std::uint64_t ticks = 0;
  std::uint64_t gaps = 0;
  std::uint64_t non_monotonic = 0;  // samples dropped because their sensor's time went backwards
};

class Resampler {
 public:
  // rate_hz: the tick grid; gap_s: a silence of the gyro longer than this is a gap
  explicit Resampler(double rate_hz = 200.0, double gap_s = 0.1);

  // Feeds one sample; returns a completed tick when this sample falls past the current one.
  // Call flush() at the end of a capture to get the last partial tick.
  std::optional<Tick> push(const ImuSample& sample);
  std::optional<Tick> flush();

  const ResamplerCounters& counters() const { return counters_; }
  double rate_hz() const { return rate_hz_; }

 private:
  std::optional<Tick> close_tick();
  void start_grid(std::int64_t time_ns);

  double rate_hz_;
  std::int64_t period_ns_;
  std::int64_t gap_ns_;
  bool started_ = false;
  std::int64_t tick_end_ns_ = 0;       // the current tick covers (tick_end − period, tick_end]
  std::int64_t last_gyro_ns_ = 0;
  bool have_gyro_time_ = false;
  bool gap_pending_ = false;
  // accumulation of the current tick
  Eigen::Vector3d gyro_integral_ = Eigen::Vector3d::Zero();  // Σ m·dt
  double gyro_dt_s_ = 0.0;
  std::int64_t tick_last_gyro_ns_ = 0;
  int gyro_count_ = 0;
  bool accel_fresh_ = false;
  bool mag_fresh_ = false;
  // latest values
  Eigen::Vector3d accel_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d mag_ = Eigen::Vector3d::Zero();
  std::int64_t accel_ns_ = 0;
  std::int64_t mag_ns_ = 0;
  bool has_accel_ = false;
  bool has_mag_ = false;
  double temperature_degC_ = 0.0;
  bool has_temperature_ = false;
  ResamplerCounters counters_;
};

}  // namespace imucal
