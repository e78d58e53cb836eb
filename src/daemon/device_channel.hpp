// Everything the reader side (io thread) and the worker thread share about one device: the
// sample ring (reader → worker), a reset request (API → worker), and the latest snapshot
// (worker → API). The worker owns the device's pipeline — the same DevicePipeline that
// `imucal replay` runs — and nothing here makes either side wait for the other.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "daemon/daemon_config.hpp"
#include "imucal/filter/calibration.hpp"
#include "core/imu_sample.hpp"
#include "pipeline/device_pipeline.hpp"
#include "pipeline/sample_ring.hpp"
#include "pipeline/triple_buffer.hpp"

namespace imucal::daemon {

// What the worker publishes about a device after each tick that changed it.
struct DeviceSnapshot {
  filter::Calibration calibration;
  ImuSample last_sample{};                 // newest sample seen, raw, with its present bits
  Eigen::Vector3d gyro_calibrated_radps = Eigen::Vector3d::Zero();  // last gyro, corrected
  // last_sample's accel and mag, corrected when the calibration estimates their errors
  // (accel_model, mag_model not none) and the sample holds them
  std::optional<Eigen::Vector3d> accel_calibrated_mps2;
  std::optional<Eigen::Vector3d> mag_calibrated_uT;
  std::array<double, 3> rates_hz{0.0, 0.0, 0.0};  // measured gyro, accel, mag sample rates
  ResamplerCounters resampler{};
  TimelineCounters timeline{};
  filter::FilterCounters filter{};
  Eigen::Vector3d rate_radps = Eigen::Vector3d::Zero();  // the filter's smoothed, calibrated rate
  std::uint64_t samples = 0;               // samples taken from the ring
  std::uint64_t sequence = 0;              // increases with every publication
  bool input_ended = false;                // a replay ended and its last tick was processed
  // why the input cannot be calibrated (InputMonitor), if it cannot
  std::optional<InputProblem> problem;
};

class DeviceChannel {
 public:
  // `prior` (a loaded state) starts the estimate instead of the method's default prior.
  DeviceChannel(const DeviceConfig& device, double worker_rate_hz,
                const std::optional<filter::Calibration>& prior);

  const DeviceConfig& device() const { return device_; }
  SampleRing& ring() { return ring_; }

  // io thread
  void mark_input_ended() { input_ended_.store(true, std::memory_order_release); }
  // Restart the estimate from `prior` at the worker's next tick.
  void request_reset(const filter::Calibration& prior);
  // Asks the worker to publish at its next tick (if anything changed). Computing a snapshot
  // costs more than a tick's filtering, so the worker does it only at the rate it is asked for.
  void request_snapshot() { snapshot_wanted_.store(true, std::memory_order_relaxed); }
  // True when the worker published since the last call; then snapshot() is the newest.
  bool take_snapshot() { return snapshots_.take(); }
  const DeviceSnapshot& snapshot() const { return snapshots_.out(); }
  // The prior the estimate started from (default or loaded), for `reset`.
  const filter::Calibration& initial_prior() const { return initial_prior_; }

  // worker thread (or the io thread once the worker no longer runs this channel): drain the
  // ring into the pipeline, apply a pending reset, publish when asked or `force_publish`.
  // `now` drives the rate measurement only.
  void process(std::chrono::steady_clock::time_point now, bool force_publish = false);

 private:
  void publish();
  void measure_rates(std::chrono::steady_clock::time_point now);

  DeviceConfig device_;
  SampleRing ring_;
  DevicePipeline pipeline_;
  filter::Calibration initial_prior_;
  TripleBuffer<DeviceSnapshot> snapshots_;

  std::atomic<bool> input_ended_{false};
  std::atomic<bool> snapshot_wanted_{true};
  bool finished_ = false;

  std::mutex reset_mutex_;  // io thread holds it only to store the prior
  std::atomic<bool> reset_pending_{false};
  filter::Calibration reset_prior_;

  // worker-only state
  ImuSample last_sample_{};
  Eigen::Vector3d last_gyro_radps_ = Eigen::Vector3d::Zero();
  std::optional<double> last_temperature_degC_;
  std::uint64_t samples_ = 0;
  std::uint64_t sequence_ = 0;
  std::array<std::uint64_t, 3> sensor_counts_{0, 0, 0};
  std::array<std::uint64_t, 3> counts_at_window_start_{0, 0, 0};
  std::array<double, 3> rates_hz_{0.0, 0.0, 0.0};
  std::chrono::steady_clock::time_point window_start_{};
  bool changed_since_publish_ = true;
};

}  // namespace imucal::daemon
