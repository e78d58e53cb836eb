// Gyro preintegration on SO(3) with parameter Jacobians (the recursive analogue of imu_tk's
// static-to-static comparison, cf. Forster et al.'s on-manifold preintegration):
//   ΔR(θ) = Π Exp(ω(θ, m_k)·dt_k),   ΔR(θ + δθ) ≈ ΔR(θ)·Exp(J·δθ),
// with the rotation noise that the gyro's white noise adds (isotropic, rad²).
// Allocation-free; one integrate() per gyro tick.
#pragma once

#include <Eigen/Core>

#include "imucal/filter/gyro_error_model.hpp"
#include "imucal/math/so3.hpp"

namespace imucal::filter {

template <int kParams>
struct GyroPreintegration {
  using Model = GyroErrorModel<kParams>;
  Eigen::Matrix3d delta_R = Eigen::Matrix3d::Identity();  // R_start_from_end
  Eigen::Matrix<double, 3, kParams> jacobian = Eigen::Matrix<double, 3, kParams>::Zero();
  double noise_var_rad2 = 0.0;  // per axis
  double duration_s = 0.0;
  double rotation_rad = 0.0;    // total angle turned (sum of |ω|·dt), for the model-error term

  void reset() { *this = GyroPreintegration{}; }

  void integrate(const typename Model::Params& theta, const Eigen::Vector3d& measured_radps,
                 double dt_s, double gyro_noise_var_radps2) {
    const Eigen::Vector3d phi = Model::rate(theta, measured_radps) * dt_s;
    Eigen::Matrix3d step;
    Eigen::Matrix3d jr;
    so3::exp_and_right_jacobian(phi, step, jr);
    // J_{k+1} = Exp(φ)ᵀ J_k + Jr(φ)·D(m)·dt
    // small fixed-size products: coefficient-based (lazyProduct), not Eigen's blocked GEMM
    // (through temporaries: a lazy product must not write the matrix it reads)
    const Eigen::Matrix<double, 3, kParams> next_jacobian =
        step.transpose().lazyProduct(jacobian) +
        Model::times_rate_jacobian(jr * dt_s, theta, measured_radps);
    const Eigen::Matrix3d next_delta_R = delta_R.lazyProduct(step);
    jacobian = next_jacobian;
    delta_R = next_delta_R;
    noise_var_rad2 += gyro_noise_var_radps2 * dt_s * dt_s;
    duration_s += dt_s;
    rotation_rad += phi.norm();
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
