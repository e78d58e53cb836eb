// The gyro error model of the robust method: eq. 14 exactly, true = W·(measured − b) with
// W = H⁻¹, keeping the products of scale and offset that the paper's eq. 15 approximates
// (docs/paper_method.md §1, docs/robust_filter.md §2). The rate is bilinear in (W, b); the filter relinearises it at
// every iterate, so nothing is approximated.
// Keeping b itself (rather than W·b) makes the zero-rate observation at rest, m̄ = b, exactly
// linear: written in W·b the offset and the scale would be coupled there, and a resting device
// would appear to say something about its scale.
// Parameter vector θ, by model (kParams):
//   3  scale       θ = [w_x, w_y, w_z]                 W = diag(w), b = 0
//   6  scale_bias  θ = [w_x, w_y, w_z, b_x, b_y, b_z]  W = diag(w)
//   12 full        θ = [W row-major (9), b (3)]
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

namespace imucal::filter {

template <int kParams>
struct GyroErrorModel {
  static_assert(kParams == 3 || kParams == 6 || kParams == 12);
  using Params = Eigen::Matrix<double, kParams, 1>;
  using RateJacobian = Eigen::Matrix<double, 3, kParams>;
  static constexpr bool kHasBias = kParams != 3;
  static constexpr int kBiasIndex = kParams == 12 ? 9 : 3;

  static Eigen::Matrix3d inverse_scale(const Params& theta) {  // W
    if constexpr (kParams == 12) {
      Eigen::Matrix3d w;
      w << theta[0], theta[1], theta[2], theta[3], theta[4], theta[5], theta[6], theta[7], theta[8];
      return w;
    } else {
      return theta.template head<3>().asDiagonal();
    }
  }
  static Eigen::Vector3d bias(const Params& theta) {  // b, rad/s
    if constexpr (kHasBias) return theta.template segment<3>(kBiasIndex);
    else return Eigen::Vector3d::Zero();
  }

  // calibrated rate ω = W·(m − b) (rad/s)
  static Eigen::Vector3d rate(const Params& theta, const Eigen::Vector3d& m) {
    if constexpr (kParams == 12) return inverse_scale(theta) * (m - bias(theta));
    else return theta.template head<3>().cwiseProduct(m - bias(theta));
  }

  // D = ∂ω/∂θ at θ
  static RateJacobian rate_jacobian(const Params& theta, const Eigen::Vector3d& m) {
    RateJacobian d = RateJacobian::Zero();
    const Eigen::Vector3d centred = m - bias(theta);
    if constexpr (kParams == 12) {
      for (int row = 0; row < 3; ++row) d.template block<1, 3>(row, 3 * row) = centred.transpose();
    } else {
      d.template leftCols<3>() = centred.asDiagonal();
    }
    if constexpr (kHasBias) d.template block<3, 3>(0, kBiasIndex) = -inverse_scale(theta);
    return d;
  }

  // ∂b/∂θ
  static RateJacobian bias_jacobian() {
    RateJacobian j = RateJacobian::Zero();
    if constexpr (kHasBias) j.template block<3, 3>(0, kBiasIndex).setIdentity();
    return j;
  }

  // θ from H and b
  static Params from_physical(const Eigen::Matrix3d& h, const Eigen::Vector3d& bias_radps) {
    Params theta = Params::Zero();
    const Eigen::Matrix3d w = h.inverse();
    if constexpr (kParams == 12) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) theta[3 * r + c] = w(r, c);
    } else {
      for (int i = 0; i < 3; ++i) theta[i] = 1.0 / h(i, i);
    }
    if constexpr (kHasBias) theta.template segment<3>(kBiasIndex) = bias_radps;
    return theta;
  }
};

}  // namespace imucal::filter
