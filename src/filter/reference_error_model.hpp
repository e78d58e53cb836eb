// The errors of the two reference sensors, estimated beside the gyro's (docs/robust_filter.md
// §4). Parameter vector r (kParams = 12), zero at the nominal sensors:
//   r[0..2]   ba, m/s²  accelerometer offset             measured_a = Sa·f + ba
//   r[3..5]   ka, 1     accelerometer scale − 1          Sa = [[1+ka0, ma0, ma1],
//   r[6..8]   h,  µT    magnetometer hard-iron offset          [0,   1+ka1, ma2],
//   r[9..11]  ma, 1     accelerometer misalignment             [0,   0,   1+ka2]]
// so that the specific force is f = Sa⁻¹·(ā − ba) (eq. 4.1) and the field m = m̄ − h (eq. 4.2).
// A track carries a leading part of r: the accelerometer's offset and scale alone
// (kAccelParams), those with the hard iron (kDiagonalParams), or all of it.
// Sa is upper triangular: the norms at rest cannot see a rotation of the accelerometer, so the
// body frame is defined by it (eq. 4.6). A track that never estimates the misalignment keeps
// at most the first kDiagonalParams components. A component the user does not estimate keeps zero
// variance and never moves.
#pragma once

#include <Eigen/Core>

namespace imucal::filter {

struct ReferenceErrorModel {
  static constexpr int kParams = 12;
  static constexpr int kDiagonalParams = 9;  // without the misalignment
  static constexpr int kAccelParams = 6;     // the accelerometer's offset and scale only
  static constexpr int kAccelBiasAt = 0;
  static constexpr int kAccelScaleAt = 3;
  static constexpr int kHardIronAt = 6;
  static constexpr int kAccelMisalignmentAt = 9;  // Sa(0,1), Sa(0,2), Sa(1,2)
  using Params = Eigen::Matrix<double, kParams, 1>;
  using Jacobian = Eigen::Matrix<double, 3, kParams>;

  // the (row, column) of Sa that misalignment component k is
  static constexpr int misalignment_row(int k) { return k == 2 ? 1 : 0; }
  static constexpr int misalignment_col(int k) { return k == 0 ? 1 : 2; }

  static Eigen::Vector3d accel_bias_mps2(const Params& r) { return r.segment<3>(kAccelBiasAt); }
  static Eigen::Vector3d accel_scale(const Params& r) {
    return Eigen::Vector3d::Ones() + r.segment<3>(kAccelScaleAt);
  }
  static Eigen::Matrix3d accel_matrix(const Params& r) {
    Eigen::Matrix3d sa = accel_scale(r).asDiagonal();
    for (int k = 0; k < 3; ++k)
      sa(misalignment_row(k), misalignment_col(k)) = r[kAccelMisalignmentAt + k];
    return sa;
  }
  static Eigen::Vector3d hard_iron_uT(const Params& r) { return r.segment<3>(kHardIronAt); }

  // eq. 4.1: specific force from a measured (mean) accelerometer reading, by back substitution
  static Eigen::Vector3d specific_force(const Params& r, const Eigen::Vector3d& measured_mps2) {
    const Eigen::Matrix3d sa = accel_matrix(r);
    const Eigen::Vector3d y = measured_mps2 - accel_bias_mps2(r);
    Eigen::Vector3d f;
    f[2] = y[2] / sa(2, 2);
    f[1] = (y[1] - sa(1, 2) * f[2]) / sa(1, 1);
    f[0] = (y[0] - sa(0, 1) * f[1] - sa(0, 2) * f[2]) / sa(0, 0);
    return f;
  }
  // ∂f/∂r: ∂f/∂ba = −Sa⁻¹, ∂f/∂Sa(i,j) = −Sa⁻¹·e_i·f_j (eq. 4.7)
  static Jacobian specific_force_jacobian(const Params& r, const Eigen::Vector3d& measured_mps2) {
    Jacobian j = Jacobian::Zero();
    const Eigen::Matrix3d sa = accel_matrix(r);
    // Sa⁻¹, upper triangular
    Eigen::Matrix3d inv = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i) inv(i, i) = 1.0 / sa(i, i);
    inv(1, 2) = -sa(1, 2) * inv(1, 1) * inv(2, 2);
    inv(0, 1) = -sa(0, 1) * inv(0, 0) * inv(1, 1);
    inv(0, 2) = -(sa(0, 1) * inv(1, 2) + sa(0, 2) * inv(2, 2)) * inv(0, 0);
    const Eigen::Vector3d f = specific_force(r, measured_mps2);
    for (int i = 0; i < 3; ++i) {
      j.col(kAccelBiasAt + i) = -inv.col(i);
      j.col(kAccelScaleAt + i) = -inv.col(i) * f[i];
    }
    for (int k = 0; k < 3; ++k)
      j.col(kAccelMisalignmentAt + k) = -inv.col(misalignment_row(k)) * f[misalignment_col(k)];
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
