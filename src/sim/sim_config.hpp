// Settings of one simulation run. Every field states its unit; kDefaultSimConfig is the
// published default (the paper scenario with the paper's noise levels).
// Fields left empty (std::optional) take their scenario's default, see the constants below.
// Option names in error messages are the `imucal sim` spellings (--rate-hz for rate_hz, ...).
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "core/imu_sample.hpp"
#include "sim/scenario.hpp"

namespace imucal::sim {

struct SimConfig {
  Scenario scenario = Scenario::paper;
  std::uint64_t seed = 1;                    // seeds every random stream of the run
  double rate_hz = 200.0;                    // Hz, nominal gyro and accelerometer sample rate
  std::optional<double> duration_s;          // s; empty = kPaperDuration_s / kTumbleDuration_s /
                                             //   kStaticDuration_s
  Vec3d scale{1.0, 1.0, 1.0};                // 1, gyro scale factors h (diagonal of H)
  Vec3d bias_radps{0.0, 0.0, 0.0};           // rad/s, body frame, gyro bias at t = 0
  double misalignment_rad = 0.0;             // rad, sigma of each off-diagonal entry of M
  double gyro_noise_radps = 0.005;           // rad/s, white-noise sigma of one gyro sample
  double accel_noise_mps2 = 0.02;            // m/s^2, white-noise sigma of one accel sample
  double mag_noise_uT = 0.2;                 // uT, white-noise sigma of one mag sample
  double bias_rw_radps_per_sqrt_s = 0.0;     // rad/s/sqrt(s), gyro bias random walk; 0 = constant
  double field_uT = 50.0;                    // uT, Earth field intensity
  double dip_deg = 60.0;                     // deg, inclination, positive = field points down
  std::optional<double> mag_rate_hz;         // Hz, magnetometer rate (<= rate_hz); empty = rate_hz
  double jitter_s = 0.0;                     // s, sigma of the sample-instant jitter; 0 = regular
  int disturbances = 0;                      // number of magnetic-disturbance episodes
  std::optional<Vec3d> lever_arm_m;          // m, body frame, IMU position from the rotation
                                             //   centre; empty = kTumbleLeverArm_m for tumble,
                                             //   zero otherwise
  Vec3d accel_bias_mps2{0.0, 0.0, 0.0};     // m/s^2, body frame, accelerometer offset
  Vec3d accel_scale{1.0, 1.0, 1.0};          // 1, accelerometer scale factors (diagonal of Sa)
  Vec3d hard_iron_uT{0.0, 0.0, 0.0};         // uT, body frame, magnetometer hard-iron offset
  double soft_iron = 0.0;                    // 1, sigma of each entry of the symmetric
                                             //   deviation of Sm from the identity
  double rotation_rate_radps = 0.5;          // rad/s, paper: rate of every rotation
  std::array<bool, 3> paper_axes{true, true, true};  // paper: the axes turned about; the turns
                                             //   about the others are rests of the same length
  bool random_attitude = false;              // static: a fixed random attitude instead of level
  // The sensor's temperature, T(t) = T0 + rise·(1 − exp(−t/τ)) (a board warming up), and the
  // gyro offset's dependence on it, bias(t) = walk(t) + slope·(T(t) − T0). Samples report T
  // only when T0 is given.
  std::optional<double> temperature_degC;    // degC, T0; empty = no temperature reported
  double temperature_rise_degC = 0.0;        // degC, T(∞) − T0
  double temperature_time_constant_s = 120.0;  // s, τ
  Vec3d bias_per_degC_radps{0.0, 0.0, 0.0};  // rad/s/degC, the offset's thermal slope
};

inline constexpr SimConfig kDefaultSimConfig{};

inline constexpr double kPaperDuration_s = 400.0;   // 18 rotations of kPaperRotation_s + pauses
inline constexpr double kPaperRotation_s = 10.0;    // s, length of each paper rotation
inline constexpr int kPaperRotations = 18;          // 3 axes x 3 pairs of +/- rotations
inline constexpr double kTumbleDuration_s = 300.0;
inline constexpr double kStaticDuration_s = 60.0;
inline constexpr Vec3d kTumbleLeverArm_m{0.06, -0.04, 0.09};

// The run length after defaults: duration_s, or the scenario's default.
double resolved_duration_s(const SimConfig& config);
// The lever arm after defaults (m, body frame).
Vec3d resolved_lever_arm_m(const SimConfig& config);
// The magnetometer rate after defaults (Hz).
double resolved_mag_rate_hz(const SimConfig& config);

// Throws imucal::ConfigError naming the option (e.g. "--gyro-noise-radps") of the first
// out-of-range or non-finite value. Ranges: rate_hz (0, 100000]; duration_s (0, 1e7] and at
// least one sample, paper >= 180; scale (0, 10]; |bias| <= 100; misalignment_rad [0, 0.5];
// noise sigmas and bias random walk >= 0; field_uT [0, 1000]; dip_deg [-90, 90]; mag_rate_hz
// (0, rate_hz]; jitter_s [0, 1/rate_hz]; disturbances [0, 1000]; |lever arm| <= 10 per axis;
// rotation_rate_radps (0, 50]; paper_axes: at least one, paper only; |accel bias| <= 50; accel scale (0, 10]; |hard iron| <= 1000;
// soft_iron [0, 0.3]; random_attitude only with the static scenario; temperature_degC
// [-60, 150], temperature_rise_degC [-100, 100], temperature_time_constant_s (0, 1e7],
// |bias_per_degC_radps| <= 0.1, and the rise and slope only with a temperature.
void validate(const SimConfig& config);

}  // namespace imucal::sim
