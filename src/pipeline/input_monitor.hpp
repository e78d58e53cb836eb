// What the input itself says about whether it can be calibrated at all: the gyro's rate while
// it streams, whether the device turned, whether a sensor is stuck at one value. Input that
// cannot be calibrated is reported as a problem with a code and a message that names the
// measured and the needed value, never answered with the prior (docs/input_problems.md).
// Allocation-free while observing; not thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/imu_sample.hpp"

namespace imucal {

struct InputProblem {
  std::string_view code;  // "no_gyro", "rate_too_low", "gaps_only", "gyro_stuck", ...
  std::string message;    // for a person: what was measured, what is needed, what to do
};

class InputMonitor {
 public:
  // The slowest gyro that calibrates: samples 80 ms apart, a margin of 20 % below the 0.1 s
  // gap limit for a jittery clock. Measured on simulated tumbles down to 10 Hz, errors stay
  // within 2.1 σ (docs/input_problems.md); the σ grows as the rate falls.
  static constexpr double kMinGyroRate_hz = 12.5;
  // A measured rate this far below the minimum still passes (a clock a little slow).
  static constexpr double kRateTolerance = 0.01;
  // Gyro intervals longer than this are gaps (the resampler's default), not the stream's rate.
  static constexpr double kGapInterval_s = 0.1;
  // Below this range on every axis the device did not turn (hand-held turns reach 1-5 rad/s).
  static constexpr double kMotionRange_radps = 0.2;
  // A sensor whose readings are bit-identical over this many samples is stuck.
  static constexpr std::uint64_t kStuckSamples = 50;
  // The accelerometer's first samples, averaged, give the direction of gravity at the start.
  static constexpr std::uint64_t kStartSamples = 50;
  // The paper method's start must be level with z up within this angle.
  static constexpr double kMaxStartTilt_deg = 30.0;

  void observe(const ImuSample& sample);

  // Samples per second while the gyro streams (gaps left out) when streaming covers at least
  // half of the input, else over the whole input; 0 before two samples.
  double gyro_rate_hz() const;
  // Largest max − min of the gyro over the axes, rad/s.
  double gyro_range_radps() const;

  // The first problem that prevents a calibration, if any. ticks: how many ticks the filter
  // received; scale_estimated: whether the model has scale factors (they need rotation);
  // protocol: the decoder's name, for advice on raising the rate.
  std::optional<InputProblem> problem(std::uint64_t ticks, bool scale_estimated,
                                      std::string_view protocol) const;
  // The paper method assumes the device starts level with z up (docs/paper_method.md): the
  // problem "not_level_z_up" when gravity at the start points more than kMaxStartTilt_deg away
  // from +z (an FRD device, z down, reads it 180 degrees away). Nothing before kStartSamples
  // accelerometer samples.
  std::optional<InputProblem> paper_start_problem() const;

  // While the input streams (the daemon): a gyro rate, measured over the last window, below
  // the minimum, or a stuck sensor. That the device has not turned yet is no problem then.
  std::optional<InputProblem> live_problem(double gyro_rate_hz, std::string_view protocol) const;

 private:
  static std::optional<InputProblem> rate_problem(double rate_hz, std::string_view protocol);
  std::optional<InputProblem> stuck_problem() const;

  struct Extremes {
    Eigen::Vector3d min = Eigen::Vector3d::Constant(1e300);
    Eigen::Vector3d max = Eigen::Vector3d::Constant(-1e300);
    std::uint64_t count = 0;
    void add(const Vec3d& v);
    bool stuck() const { return count >= kStuckSamples && (max - min).maxCoeff() == 0.0; }
  };

  Extremes gyro_;
  Extremes accel_;
  Eigen::Vector3d start_accel_sum_ = Eigen::Vector3d::Zero();  // of the first kStartSamples
  std::uint64_t gyro_count_ = 0;
  std::int64_t first_gyro_ns_ = 0;
  std::int64_t last_gyro_ns_ = 0;
  std::uint64_t streaming_intervals_ = 0;  // gyro intervals shorter than a gap
  double streaming_s_ = 0.0;               // their total length
};

}  // namespace imucal
