// The errors of the two reference sensors, estimated beside the gyro's (docs/robust_filter.md
// §4). Parameter vector r (kRefParams = 9), zero at the nominal sensors:
//   r[0..2]  ba, m/s²   accelerometer offset            measured_a = diag(1 + ka)·f + ba
//   r[3..5]  ka, 1      accelerometer scale − 1
//   r[6..8]  h,  µT     magnetometer hard-iron offset   measured_m = m + h
// so that the specific force is f = (ā − ba) ⊘ (1 + ka) (eq. 4.1) and the field m = m̄ − h
// (eq. 4.2). A component the user does not estimate keeps zero variance and never moves.
#pragma once

#include <Eigen/Core>

namespace imucal::filter {

struct ReferenceErrorModel {
  static constexpr int kParams = 9;
  static constexpr int kAccelBiasAt = 0;
  static constexpr int kAccelScaleAt = 3;
  static constexpr int kHardIronAt = 6;
  using Params = Eigen::Matrix<double, kParams, 1>;
  using Jacobian = Eigen::Matrix<double, 3, kParams>;

  static Eigen::Vector3d accel_bias_mps2(const Params& r) { return r.segment<3>(kAccelBiasAt); }
  static Eigen::Vector3d accel_scale(const Params& r) {
    return Eigen::Vector3d::Ones() + r.segment<3>(kAccelScaleAt);
  }
  static Eigen::Vector3d hard_iron_uT(const Params& r) { return r.segment<3>(kHardIronAt); }

  // eq. 4.1: specific force from a measured (mean) accelerometer reading
  static Eigen::Vector3d specific_force(const Params& r, const Eigen::Vector3d& measured_mps2) {
    return (measured_mps2 - accel_bias_mps2(r)).cwiseQuotient(accel_scale(r));
  }
  // ∂f/∂r
  static Jacobian specific_force_jacobian(const Params& r, const Eigen::Vector3d& measured_mps2) {
    Jacobian j = Jacobian::Zero();
    const Eigen::Vector3d scale = accel_scale(r);
    const Eigen::Vector3d f = specific_force(r, measured_mps2);
    for (int i = 0; i < 3; ++i) {
      j(i, kAccelBiasAt + i) = -1.0 / scale[i];
      j(i, kAccelScaleAt + i) = -f[i] / scale[i];
    }
    return j;
  }
  // eq. 4.2: the field from a measured magnetometer reading
  static Eigen::Vector3d field(const Params& r, const Eigen::Vector3d& measured_uT) {
    return measured_uT - hard_iron_uT(r);
  }
  // ∂m/∂r
  static Jacobian field_jacobian() {
    Jacobian j = Jacobian::Zero();
    j.block<3, 3>(0, kHardIronAt) = -Eigen::Matrix3d::Identity();
    return j;
  }
  // eq. 4.3: ∂(x/|x|)/∂r for x(r) with ∂x/∂r = dx: (I − u uᵀ)/|x| · dx
  static Jacobian direction_jacobian(const Eigen::Vector3d& x, const Jacobian& dx) {
    const double norm = x.norm();
    if (!(norm > 0.0)) return Jacobian::Zero();
    const Eigen::Vector3d u = x / norm;
    return (Eigen::Matrix3d::Identity() - u * u.transpose()) * dx / norm;
  }
};

}  // namespace imucal::filter
