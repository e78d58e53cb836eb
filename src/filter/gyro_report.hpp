// The gyro part of a published calibration from a track's θ and its covariance
// (docs/robust_filter.md §7): H = W⁻¹ and b, with the covariance mapped by the Jacobian
// dH = −H·dW·H (and db = db) to the σ of every entry of H and of b.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "imucal/filter/calibration.hpp"
#include "filter/gyro_error_model.hpp"
#include "filter/kalman.hpp"

namespace imucal::filter {

// Fills c.matrix, c.bias_radps, c.matrix_sigma, c.scale_sigma and c.bias_sigma_radps.
template <int kParams>
void report_gyro(const typename GyroErrorModel<kParams>::Params& theta,
                 const Covariance<kParams>& theta_covariance, Calibration& c) {
  using Model = GyroErrorModel<kParams>;
  const Eigen::Matrix3d W = Model::inverse_scale(theta);
  const Eigen::Matrix3d H = W.inverse();
  c.matrix = H;
  c.bias_radps = Model::bias(theta);
  // Linear map from δθ to [vec(H) row-major (9), b (3)]
  Eigen::Matrix<double, 12, kParams> G = Eigen::Matrix<double, 12, kParams>::Zero();
  for (int p = 0; p < kParams; ++p) {
    typename Model::Params e = Model::Params::Zero();
    e[p] = 1.0;
    const Eigen::Matrix3d dH = -H * Model::inverse_scale(e) * H;
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) G(3 * r + col, p) = dH(r, col);
    G.template block<3, 1>(9, p) = Model::bias(e);
  }
  const Eigen::Matrix<double, 12, 12> cov = G * theta_covariance * G.transpose();
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col)
      c.matrix_sigma(r, col) = std::sqrt(std::max(cov(3 * r + col, 3 * r + col), 0.0));
  for (int i = 0; i < 3; ++i) {
    c.scale_sigma[i] = c.matrix_sigma(i, i);
    c.bias_sigma_radps[i] = Model::kHasBias ? std::sqrt(std::max(cov(9 + i, 9 + i), 0.0)) : 0.0;
  }
}

}  // namespace imucal::filter
