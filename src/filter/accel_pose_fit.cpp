#include "filter/accel_pose_fit.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

namespace imucal::filter {

namespace {
using Model = ReferenceErrorModel;
constexpr int kMaxIterations = 20;
constexpr double kConvergedStep_sigma = 1e-6;  // of the prior σ
}  // namespace

void AccelPoseFit::reset(const Params& prior, const Params& prior_sigma, double gravity_mps2,
                         double norm_floor_mps2) {
  prior_ = prior;
  estimate_ = prior;
  gravity_mps2_ = gravity_mps2;
  norm_floor_mps2_ = norm_floor_mps2;
  covariance_.setZero();
  for (int i = 0; i < Model::kParams; ++i) {
    const bool accel = i < Model::kHardIronAt || i >= Model::kAccelMisalignmentAt;
    estimated_[i] = accel && prior_sigma[i] > 0.0;
    prior_information_[i] = estimated_[i] ? 1.0 / (prior_sigma[i] * prior_sigma[i]) : 0.0;
    if (estimated_[i]) covariance_(i, i) = prior_sigma[i] * prior_sigma[i];
  }
  poses_.clear();
  poses_.reserve(kMaxPoses);  // add() runs inside a calibrator's step, which never allocates
  normalised_residual_ = 0.0;
}

double AccelPoseFit::sigma(int component) const {
  return std::sqrt(std::max(covariance_(component, component), 0.0));
}

void AccelPoseFit::release(int component, double prior_sigma) {
  if (estimated_[component] || !(prior_sigma > 0.0)) return;
  estimated_[component] = true;
  prior_information_[component] = 1.0 / (prior_sigma * prior_sigma);
  covariance_(component, component) = prior_sigma * prior_sigma;
  if (!poses_.empty()) solve();
}

void AccelPoseFit::add(const Eigen::Vector3d& mean_reading_mps2, double mean_noise_var_mps4) {
  const double weight = 1.0 / std::max(mean_noise_var_mps4, 1e-12);
  const Eigen::Vector3d up = mean_reading_mps2.normalized();
  const double merge_cos = std::cos(kMergeAngle_rad);
  Pose* into = nullptr;
  if (!poses_.empty() && poses_.back().mean().normalized().dot(up) > merge_cos) {
    into = &poses_.back();
  } else if (poses_.size() >= kMaxPoses) {
    into = &*std::max_element(poses_.begin(), poses_.end(), [&](const Pose& a, const Pose& b) {
      return a.mean().normalized().dot(up) < b.mean().normalized().dot(up);
    });
  } else {
    into = &poses_.emplace_back();
  }
  into->weighted_sum += weight * mean_reading_mps2;
  into->weight += weight;
  solve();
}

void AccelPoseFit::solve() {
  // Gauss–Newton on Σ (g − |f_k(r)|)²/v_k + Σ (r − r₀)ᵢ²/σᵢ² (eq. 4.8), from the last solution
  Params r = estimate_;
  Covariance information = Covariance::Zero();
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    information = prior_information_.asDiagonal();
    Params gradient = prior_information_.cwiseProduct(prior_ - r);
    double chi2 = 0.0;
    for (const Pose& pose : poses_) {
      const Eigen::Vector3d a = pose.mean();
      const Eigen::Vector3d f = Model::specific_force(r, a);
      const double norm = f.norm();
      if (!(norm > 0.0)) continue;
      const Eigen::Matrix<double, 1, Model::kParams> row =
          f.transpose() / norm * Model::specific_force_jacobian(r, a);
      const double w = 1.0 / pose.norm_var(norm_floor_mps2_);
      const double residual = gravity_mps2_ - norm;
      information.noalias() += w * row.transpose() * row;
      gradient.noalias() += w * row.transpose() * residual;
      chi2 += w * residual * residual;
    }
    normalised_residual_ = poses_.empty() ? 0.0 : chi2 / static_cast<double>(poses_.size());
    // components held at their prior: an identity row, no step
    for (int i = 0; i < Model::kParams; ++i) {
      if (estimated_[i]) continue;
      information.row(i).setZero();
      information.col(i).setZero();
      information(i, i) = 1.0;
      gradient[i] = 0.0;
    }
    const Eigen::LDLT<Covariance> ldlt(information);
    if (ldlt.info() != Eigen::Success) return;  // keep the last solution
    const Params step = ldlt.solve(gradient);
    if (!step.allFinite()) return;
    r += step;
    double step_in_sigmas = 0.0;
    for (int i = 0; i < Model::kParams; ++i)
      if (estimated_[i])
        step_in_sigmas = std::max(step_in_sigmas, std::abs(step[i]) * std::sqrt(prior_information_[i]));
    if (step_in_sigmas < kConvergedStep_sigma) break;
  }
  // the covariance at the solution: the inverse of the information (eq. 4.8)
  const Eigen::LDLT<Covariance> ldlt(information);
  if (ldlt.info() != Eigen::Success) return;
  Covariance cov = ldlt.solve(Covariance::Identity());
  for (int i = 0; i < Model::kParams; ++i) {
    if (estimated_[i]) continue;
    cov.row(i).setZero();
    cov.col(i).setZero();
  }
  if (!cov.allFinite()) return;
  estimate_ = r;
  // scaled by the misfit where the poses do not fit the model (eq. 4.10): an accelerometer
  // with scale errors fitted by its offsets alone, or rests that were not at rest
  covariance_ = 0.5 * (cov + cov.transpose()) * std::max(1.0, normalised_residual_);
}

}  // namespace imucal::filter
