// Frames and the noise-free sensor models of the simulator. The simulator, and every test that
// checks a filter against it, compute the ideal readings through these functions only.
//
// Navigation frame (nav): right-handed, z up, x along the horizontal component of the Earth
// field (magnetic north), y = z × x (west): "NWU". The rotation centre is fixed in nav.
// Body frame: the IMU's common sensor frame; it coincides with nav at the identity attitude
// (device level, x facing magnetic north). R_nav_from_body maps body coordinates to nav ones.
//
// Gravity is g_nav = (0, 0, -9.80665) m/s^2. The accelerometer measures specific force
// f = a - g, so a level device at rest reads (0, 0, +9.80665).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "core/units.hpp"

namespace imucal::sim {

// Gravity vector in nav, m/s^2 (z up, so it points along -z).
inline Eigen::Vector3d gravity_nav_mps2() {
  return {0.0, 0.0, -units::kStandardGravity_mps2};
}

// Earth field in nav, microtesla: intensity `field_uT`, inclination (dip) `dip_deg` in degrees,
// positive when the field points below the horizon (northern hemisphere):
// m_nav = F (cos I, 0, -sin I).
inline Eigen::Vector3d earth_field_nav_uT(double field_uT, double dip_deg) {
  const double dip_rad = units::deg_to_rad(dip_deg);
  return {field_uT * std::cos(dip_rad), 0.0, -field_uT * std::sin(dip_rad)};
}

// Ideal accelerometer reading (body frame, m/s^2) of an IMU mounted at `lever_arm_body_m` from
// a fixed rotation centre, for body rate omega (rad/s) and angular acceleration alpha (rad/s^2),
// both in body axes: f_body = alpha × r + omega × (omega × r) - R^T g_nav.
inline Eigen::Vector3d specific_force_body_mps2(const Eigen::Matrix3d& R_nav_from_body,
                                                const Eigen::Vector3d& omega_body_radps,
                                                const Eigen::Vector3d& alpha_body_radps2,
                                                const Eigen::Vector3d& lever_arm_body_m) {
  const Eigen::Vector3d& r = lever_arm_body_m;
  return alpha_body_radps2.cross(r) + omega_body_radps.cross(omega_body_radps.cross(r)) -
         R_nav_from_body.transpose() * gravity_nav_mps2();
}

// Ideal magnetometer reading (body frame, microtesla) of a nav-frame field (Earth field plus
// any disturbance): m_body = R^T m_nav.
inline Eigen::Vector3d mag_body_uT(const Eigen::Matrix3d& R_nav_from_body,
                                   const Eigen::Vector3d& field_nav_uT) {
  return R_nav_from_body.transpose() * field_nav_uT;
}

// Gyro error model without noise (rad/s, body frame): measured = H * true + bias (paper eq. 1).
inline Eigen::Vector3d gyro_measured_radps(const Eigen::Matrix3d& H,
                                           const Eigen::Vector3d& true_rate_body_radps,
                                           const Eigen::Vector3d& bias_radps) {
  return H * true_rate_body_radps + bias_radps;
}

}  // namespace imucal::sim
