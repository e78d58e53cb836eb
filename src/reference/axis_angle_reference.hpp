// The paper's "true" rate (eq. 18–22, docs/paper_method.md §3): per-axis angles from the
// accelerometer and the magnetometer, unwrapped, differenced over one sample.
//
// Axis convention (the paper does not state one): body x forward, y left, z up; the
// accelerometer reads specific force (+g on z when level); the horizontal field points along
// nav +x. With these, a positive rotation about each body axis from the level, north-facing
// start increases the matching angle:
//   alpha = atan2(a_y, a_z)     rotation about x   (eq. 19, first)
//   beta  = atan2(−a_x, a_z)    rotation about y   (eq. 19, second)
//   gamma = atan2(−m_y, m_x)    rotation about z   (eq. 21, third: from the magnetometer)
// and y^w = (angle_k − angle_{k−1}) / Δt (eq. 22). Valid only for rotation about one axis at a
// time starting level — the paper's own limitation, kept on purpose.
#pragma once

#include <Eigen/Core>
#include <optional>

namespace imucal::reference {

class AxisAngleReference {
 public:
  // Feeds one accelerometer (m/s²) and magnetometer (µT) pair taken at time_s; returns the
  // reference body rate (rad/s) once a previous pair exists and time advanced.
  std::optional<Eigen::Vector3d> update(double time_s, const Eigen::Vector3d& accel_mps2,
                                        const Eigen::Vector3d& mag_uT);
  void reset() { has_previous_ = false; }

  // eq. 19/21 angles (rad, wrapped to (−pi, pi]) for one pair
  static Eigen::Vector3d angles(const Eigen::Vector3d& accel_mps2, const Eigen::Vector3d& mag_uT);

 private:
  bool has_previous_ = false;
  double previous_time_s_ = 0.0;
  Eigen::Vector3d previous_angles_ = Eigen::Vector3d::Zero();  // unwrapped
};

}  // namespace imucal::reference
