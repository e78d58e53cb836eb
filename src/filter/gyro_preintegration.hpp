// Gyro preintegration on SO(3) with parameter Jacobians (the recursive analogue of imu_tk's
// static-to-static comparison, cf. Forster et al.'s on-manifold preintegration):
//   ΔR(θ) = Π Exp(ω(θ, m_k)·dt_k),   ΔR(θ + δθ) ≈ ΔR(θ)·Exp(J·δθ),
// with the rotation noise that the gyro's white noise adds (isotropic, rad²).
// Allocation-free; one integrate() per gyro tick.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "filter/gyro_error_model.hpp"
#include "math/so3.hpp"

// Complete unrolling of a loop of N iterations (GCC and clang).
#define IMUCAL_UNROLL_PRAGMA(x) _Pragma(#x)
#define IMUCAL_UNROLL(n) IMUCAL_UNROLL_PRAGMA(GCC unroll n)

namespace imucal::filter {

template <int kParams>
struct GyroPreintegration {
  using Model = GyroErrorModel<kParams>;
  Eigen::Matrix3d delta_R = Eigen::Matrix3d::Identity();  // R_start_from_end
  // ΔR·J: the Jacobian of the end attitude in the stretch's start frame (see integrate())
  Eigen::Matrix<double, 3, kParams> start_frame_jacobian =
      Eigen::Matrix<double, 3, kParams>::Zero();
  double noise_var_rad2 = 0.0;  // per axis
  double duration_s = 0.0;
  double rotation_rad = 0.0;    // total angle turned (sum of |ω|·dt), for the model-error term

  void reset() { *this = GyroPreintegration{}; }

  // J = ∂Log(ΔR(θ)⁻¹·ΔR(θ + δθ))/∂δθ, in the end frame: ΔR(θ + δθ) ≈ ΔR(θ)·Exp(J·δθ).
  Eigen::Matrix<double, 3, kParams> jacobian() const {
    return delta_R.transpose().lazyProduct(start_frame_jacobian);
  }

  // The first-order move to θ + δθ, given correction_rad = J·δθ: ΔR ← ΔR·Exp(J·δθ), with the
  // end-frame Jacobian kept as it is.
  void move_first_order(const Eigen::Vector3d& correction_rad) {
    const Eigen::Matrix<double, 3, kParams> end_frame_jacobian = jacobian();
    delta_R = delta_R * so3::exp(correction_rad);
    start_frame_jacobian = delta_R.lazyProduct(end_frame_jacobian);
  }

  // One gyro tick, φ = ω(θ, m)·dt: ΔR_{k+1} = ΔR_k·Exp(φ) and J_{k+1} = Exp(φ)ᵀ·J_k + Jr(φ)·D(m)·dt.
  // The Jacobian is kept in the start frame, K = ΔR·J, where the recursion needs no rotation of
  // the old Jacobian: K_{k+1} = K_k + ΔR_{k+1}·Jr(φ)·D(m)·dt. Spelt out over plain arrays with
  // fully unrolled loops: it runs once per tick and again for every re-integration of a
  // stretch, and at -O2 neither Eigen's small product kernels nor rolled loops keep the 3×3
  // and 3×kParams matrices in registers.
  void integrate(const typename Model::Params& theta, const Eigen::Vector3d& measured_radps,
                 double dt_s, double gyro_noise_var_radps2) {
    const Eigen::Vector3d centred = measured_radps - Model::bias(theta);
    const Eigen::Vector3d phi = Model::rate(theta, measured_radps) * dt_s;
    const double theta2 = phi.squaredNorm();
    const so3::RodriguesCoefficients k = so3::rodrigues_coefficients(theta2);
    double step[3][3];  // Exp(φ) = (1 − bθ²)·I + b·φφᵀ + a·[φ]x, [row][col]
    double jr_dt[3][3];  // Jr(φ)·dt = ((1 − cθ²)·I + c·φφᵀ − b·[φ]x)·dt
    IMUCAL_UNROLL(3)
    for (int r = 0; r < 3; ++r) {
      IMUCAL_UNROLL(3)
      for (int c = 0; c < 3; ++c) {
        step[r][c] = k.b * phi[r] * phi[c];
        jr_dt[r][c] = k.c * phi[r] * phi[c];
      }
      step[r][r] += 1.0 - k.b * theta2;
      jr_dt[r][r] += 1.0 - k.c * theta2;
    }
    const double skew[3][3] = {{0.0, -phi[2], phi[1]}, {phi[2], 0.0, -phi[0]},
                               {-phi[1], phi[0], 0.0}};
    IMUCAL_UNROLL(3)
    for (int r = 0; r < 3; ++r) {
      IMUCAL_UNROLL(3)
      for (int c = 0; c < 3; ++c) {
        step[r][c] += k.a * skew[r][c];
        jr_dt[r][c] = (jr_dt[r][c] - k.b * skew[r][c]) * dt_s;
      }
    }
    // ΔR_{k+1} = ΔR_k·Exp(φ)
    double next_delta_R[3][3];
    IMUCAL_UNROLL(3)
    for (int r = 0; r < 3; ++r) {
      IMUCAL_UNROLL(3)
      for (int c = 0; c < 3; ++c)
        next_delta_R[r][c] = delta_R(r, 0) * step[0][c] + delta_R(r, 1) * step[1][c] +
                             delta_R(r, 2) * step[2][c];
    }
    // G = ΔR_{k+1}·Jr(φ)·dt, then K += G·D with D = ∂ω/∂θ (gyro_error_model.hpp)
    double g[3][3];
    IMUCAL_UNROLL(3)
    for (int r = 0; r < 3; ++r) {
      IMUCAL_UNROLL(3)
      for (int c = 0; c < 3; ++c)
        g[r][c] = next_delta_R[r][0] * jr_dt[0][c] + next_delta_R[r][1] * jr_dt[1][c] +
                  next_delta_R[r][2] * jr_dt[2][c];
    }
    IMUCAL_UNROLL(3)
    for (int r = 0; r < 3; ++r) {
      if constexpr (kParams == 12) {
        IMUCAL_UNROLL(3)
        for (int i = 0; i < 3; ++i) {
          IMUCAL_UNROLL(3)
          for (int j = 0; j < 3; ++j) {
            start_frame_jacobian(r, 3 * i + j) += g[r][i] * centred[j];
            start_frame_jacobian(r, Model::kBiasIndex + j) -= g[r][i] * theta[3 * i + j];
          }
        }
      } else {
        IMUCAL_UNROLL(3)
        for (int j = 0; j < 3; ++j) {
          start_frame_jacobian(r, j) += g[r][j] * centred[j];
          if constexpr (Model::kHasBias)
            start_frame_jacobian(r, Model::kBiasIndex + j) -= g[r][j] * theta[j];
        }
      }
      IMUCAL_UNROLL(3)
      for (int c = 0; c < 3; ++c) delta_R(r, c) = next_delta_R[r][c];
    }
    noise_var_rad2 += gyro_noise_var_radps2 * dt_s * dt_s;
    duration_s += dt_s;
    rotation_rad += std::sqrt(theta2);
  }

  // Only noise, duration and angle turned; delta_R and jacobian are left for a later
  // integration of the same ticks (a stretch whose geometry may never be needed at this θ).
  void accumulate(const typename Model::Params& theta, const Eigen::Vector3d& measured_radps,
                  double dt_s, double gyro_noise_var_radps2) {
    noise_var_rad2 += gyro_noise_var_radps2 * dt_s * dt_s;
    duration_s += dt_s;
    rotation_rad += Model::rate(theta, measured_radps).norm() * dt_s;
  }
};

}  // namespace imucal::filter
