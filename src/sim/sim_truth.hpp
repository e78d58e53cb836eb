// The ground truth of a simulation run: what a calibration of the produced samples should find.
// Model: measured_gyro = H * true_rate + bias + noise (rad/s, body frame), H = diag(scale)(I + M);
// measured_accel = Sa * f + ba + noise (m/s^2), Sa = diag(accel_scale);
// measured_mag = Sm * m + h + noise (uT), Sm symmetric. bias = walk + slope·(T − T0).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sim/disturbance_episode.hpp"
#include "sim/scenario.hpp"

namespace imucal::sim {

struct SimTruth {
  Scenario scenario = Scenario::paper;
  std::uint64_t seed = 1;
  double rate_hz = 0.0;                                       // Hz, nominal sample rate
  double duration_s = 0.0;                                    // s
  std::int64_t samples = 0;                                   // rows the run produces
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();       // H, 1
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();            // diag(H), 1
  Eigen::Vector3d bias_radps = Eigen::Vector3d::Zero();       // rad/s, bias at the last sample
  Eigen::Vector3d bias_initial_radps = Eigen::Vector3d::Zero();  // rad/s, bias at t = 0
  double bias_rw_radps_per_sqrt_s = 0.0;                      // rad/s/sqrt(s)
  double gyro_noise_radps = 0.0;                              // rad/s, per-sample sigma
  double accel_noise_mps2 = 0.0;                              // m/s^2, per-sample sigma
  double mag_noise_uT = 0.0;                                  // uT, per-sample sigma
  Eigen::Vector3d lever_arm_m = Eigen::Vector3d::Zero();      // m, body frame
  double field_uT = 0.0;                                      // uT
  double dip_deg = 0.0;                                       // deg
  double mag_rate_hz = 0.0;                                   // Hz
  double jitter_s = 0.0;                                      // s, sigma
  std::vector<DisturbanceEpisode> disturbances;               // sorted by start_s
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();  // m/s^2, ba
  Eigen::Vector3d accel_scale = Eigen::Vector3d::Ones();      // diag(Sa), 1
  Eigen::Vector3d hard_iron_uT = Eigen::Vector3d::Zero();     // uT, h
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();    // Sm as simulated, 1
  bool reports_temperature = false;                           // samples carry temperature_degC
  double temperature_initial_degC = 0.0;                      // degC, T0
  double temperature_degC = 0.0;                              // degC, at the last sample
  Eigen::Vector3d bias_per_degC_radps = Eigen::Vector3d::Zero();  // rad/s/degC
};

}  // namespace imucal::sim
