#include "pipeline/input_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace imucal {
namespace {

std::string format_number(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

// Where the rate is set, for the logs and links whose rate users meet as too low.
std::string raise_rate_advice(std::string_view protocol) {
  if (protocol == "mavlink" || protocol == "tlog") {
    return " Raise the autopilot's IMU stream rate: on ArduPilot the SRn_RAW_SENS parameter of "
           "the link's port (RAW_IMU, SCALED_IMU2/3, in Hz); on PX4 `mavlink stream -d DEVICE "
           "-s HIGHRES_IMU -r 200` or the MAVLink instance's mode. A ground station's log "
           "(.tlog) keeps the rate the station asked for; the flight controller's own log "
           "(ULog, DataFlash) usually has the IMU at its full rate.";
  }
  if (protocol == "dataflash" || protocol == "dataflash_text") {
    return " Log the IMU faster: the IMU_FAST bit of ArduPilot's LOG_BITMASK writes it at the "
           "main loop rate. A log with batch sampler records (INS_LOG_BAT_MASK; `imucal decode "
           "--list` shows ISBD rows) has the gyro at the sensor's rate: --options "
           "'{\"batch_sampler\":true}'.";
  }
  if (protocol == "witmotion") {
    return " Set the sensor's return rate higher (WitMotion RATE register, e.g. 100 Hz).";
  }
  return "";
}

}  // namespace

void InputMonitor::Extremes::add(const Vec3d& v) {
  const Eigen::Vector3d x(v[0], v[1], v[2]);
  min = min.cwiseMin(x);
  max = max.cwiseMax(x);
  ++count;
}

void InputMonitor::observe(const ImuSample& s) {
  if (s.has_gyro()) {
    if (gyro_count_ > 0) {
      // (in double: times are any int64, and their difference may not fit)
      const double dt_s = (static_cast<double>(s.time_ns) - static_cast<double>(last_gyro_ns_)) * 1e-9;
      if (dt_s > 0.0 && dt_s <= kGapInterval_s) {
        ++streaming_intervals_;
        streaming_s_ += dt_s;
      }
    }
    if (gyro_count_ == 0) first_gyro_ns_ = s.time_ns;
    last_gyro_ns_ = s.time_ns;
    ++gyro_count_;
    gyro_.add(s.gyro_radps);
  }
  if (s.has_accel()) {
    if (accel_.count < kStartSamples)
      start_accel_sum_ += Eigen::Vector3d(s.accel_mps2[0], s.accel_mps2[1], s.accel_mps2[2]);
    accel_.add(s.accel_mps2);
  }
}

double InputMonitor::gyro_rate_hz() const {
  if (gyro_count_ < 2) return 0.0;
  const double span_s =
      (static_cast<double>(last_gyro_ns_) - static_cast<double>(first_gyro_ns_)) * 1e-9;
  // The rate while streaming, when the stream covers most of the input; else (a gyro that
  // comes mostly slower than the gap limit) the mean over the whole input.
  if (streaming_s_ >= 0.5 * span_s && streaming_s_ > 0.0)
    return static_cast<double>(streaming_intervals_) / streaming_s_;
  return span_s > 0.0 ? static_cast<double>(gyro_count_ - 1) / span_s : 0.0;
}

double InputMonitor::gyro_range_radps() const {
  return gyro_.count == 0 ? 0.0 : (gyro_.max - gyro_.min).maxCoeff();
}

std::optional<InputProblem> InputMonitor::problem(std::uint64_t ticks, bool scale_estimated,
                                                  std::string_view protocol) const {
  if (gyro_count_ < 2) {
    return InputProblem{"no_gyro", gyro_count_ == 0 ? "the input holds no gyro samples"
                                                    : "the input holds a single gyro sample"};
  }
  if (auto slow = rate_problem(gyro_rate_hz(), protocol)) return slow;
  if (ticks == 0) {
    return InputProblem{"gaps_only",
                        "no stretch of input to calibrate from: every gyro sample follows the "
                        "previous one by more than " +
                            format_number("%.1f", kGapInterval_s) + " s"};
  }
  if (auto stuck = stuck_problem()) return stuck;
  if (scale_estimated && gyro_range_radps() < kMotionRange_radps) {
    return InputProblem{
        "no_motion", "the device did not turn: the gyro stays within " +
                         format_number("%.3f", gyro_range_radps()) + " rad/s (a turn needs " +
                         format_number("%.1f", kMotionRange_radps) +
                         " rad/s or more), so no scale factor can be estimated. Turn the device "
                         "about each of its axes, stopping in between."};
  }
  return std::nullopt;
}

std::optional<InputProblem> InputMonitor::paper_start_problem() const {
  if (accel_.count < kStartSamples || start_accel_sum_.norm() == 0.0) return std::nullopt;
  const Eigen::Vector3d g = start_accel_sum_ / static_cast<double>(kStartSamples);
  const double tilt_deg = std::acos(std::clamp(g.z() / g.norm(), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  if (tilt_deg <= kMaxStartTilt_deg) return std::nullopt;
  std::string text = "the paper method assumes a level start with z up; at the start the "
                     "accelerometer reads (" +
                     format_number("%.2f", g.x()) + ", " + format_number("%.2f", g.y()) + ", " +
                     format_number("%.2f", g.z()) + ") m/s^2, " +
                     format_number("%.0f", tilt_deg) + " degrees from +z";
  if (tilt_deg > 150.0) text += " (a z-down frame such as FRD, as PX4, ArduPilot and MAVLink send)";
  text += ". Use the robust method (the default), which does not depend on which way is up.";
  return InputProblem{"not_level_z_up", text};
}

std::optional<InputProblem> InputMonitor::live_problem(double gyro_rate_hz,
                                                       std::string_view protocol) const {
  if (gyro_rate_hz > 0.0) {
    if (auto slow = rate_problem(gyro_rate_hz, protocol)) return slow;
  }
  return stuck_problem();
}

std::optional<InputProblem> InputMonitor::rate_problem(double rate_hz, std::string_view protocol) {
  if (rate_hz >= kMinGyroRate_hz * (1.0 - kRateTolerance)) return std::nullopt;
  return InputProblem{"rate_too_low", "the gyro arrives at " + format_number("%.1f", rate_hz) +
                                          " Hz; calibration needs " +
                                          format_number("%.1f", kMinGyroRate_hz) + " Hz or more." +
                                          raise_rate_advice(protocol)};
}

std::optional<InputProblem> InputMonitor::stuck_problem() const {
  if (gyro_.stuck()) {
    return InputProblem{"gyro_stuck", "the gyro reads the same value in all " +
                                          std::to_string(gyro_.count) +
                                          " samples: the sensor or its driver is stuck"};
  }
  if (accel_.stuck()) {
    return InputProblem{"accel_stuck", "the accelerometer reads the same value in all " +
                                           std::to_string(accel_.count) +
                                           " samples: the sensor or its driver is stuck"};
  }
  return std::nullopt;
}

}  // namespace imucal
