// The ground-truth state of a simulation at its latest sample instant t_k.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace imucal::sim {

struct SimState {
  std::int64_t index = 0;                 // 1-based number of the latest sample (0 = none yet)
  double time_s = 0.0;                    // s, true instant t_k of the latest sample
  double interval_s = 0.0;                // s, t_k - t_{k-1} (t_0 = 0)
  Eigen::Matrix3d R_nav_from_body = Eigen::Matrix3d::Identity();  // attitude at t_k
  Eigen::Vector3d omega_body_radps = Eigen::Vector3d::Zero();     // rad/s, instantaneous at t_k
  Eigen::Vector3d alpha_body_radps2 = Eigen::Vector3d::Zero();    // rad/s^2, instantaneous at t_k
  // rad/s, Log(R_{k-1}^T R_k) / interval_s: the true rate the gyro sample k measures.
  Eigen::Vector3d mean_rate_body_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_radps = Eigen::Vector3d::Zero();           // rad/s, gyro bias at t_k
  Eigen::Vector3d bias_walk_radps = Eigen::Vector3d::Zero();      // rad/s, its random-walk part
  double temperature_degC = 0.0;                                  // degC, at t_k
  Eigen::Vector3d disturbance_nav_uT = Eigen::Vector3d::Zero();   // uT, nav, added field at t_k
};

}  // namespace imucal::sim
