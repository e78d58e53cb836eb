// A recursive sphere fit of the magnetometer's hard-iron offset, with its covariance
// (docs/robust_filter.md §5). Every reading of an undisturbed field lies on a sphere about h:
// |m̄ − h|² = F², which is linear in x = [h (3), c = F² − |h|²] as
//     2·m̄ᵀh + c = |m̄|²                                        (eq. 5.1)
// A noise e on m̄ moves the left side against the right by 2·(m̄ − h)ᵀe, so each equation has
// the variance 4·F²·σ² (eq. 5.2). Recursive least squares on x keeps the estimate and its
// covariance; it needs no attitude, so it works from the first sample, before the field can
// serve as a reference. Each equation's innovation, normalised by its predicted variance, is
// χ² with one degree of freedom while the sphere holds: their mean tells a sphere from a
// soft-iron ellipsoid or a field disturbed throughout (eq. 5.4), and the published covariance
// is scaled by it. Plain arithmetic, allocation-free; not thread-safe.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace imucal::filter {

class HardIronSphereFit {
 public:
  // prior: h = 0 with σ prior_sigma_uT per axis; c vague
  explicit HardIronSphereFit(double prior_sigma_uT = 60.0) { reset(prior_sigma_uT); }

  void reset(double prior_sigma_uT) {
    x_.setZero();
    P_.setZero();
    P_.topLeftCorner<3, 3>().diagonal().setConstant(prior_sigma_uT * prior_sigma_uT);
    constexpr double kVagueFieldSquare_uT2 = 1e4;  // F² − |h|², up to (100 µT)² and more
    P_(3, 3) = kVagueFieldSquare_uT2 * kVagueFieldSquare_uT2;
    count_ = 0;
    nis_sum_ = 0.0;
  }

  // One reading m̄ (µT) with per-axis noise variance noise_var_uT2.
  void add(const Eigen::Vector3d& measured_uT, double noise_var_uT2) {
    const Eigen::Vector4d a(2.0 * measured_uT[0], 2.0 * measured_uT[1], 2.0 * measured_uT[2], 1.0);
    const double y = measured_uT.squaredNorm();
    // eq. 5.2 at the current estimate (the prior's field until the fit has one)
    const double field_uT2 = std::max((measured_uT - hard_iron_uT()).squaredNorm(), 1.0);
    const double var = 4.0 * field_uT2 * noise_var_uT2;
    const Eigen::Vector4d Pa = P_ * a;
    const double s = a.dot(Pa) + var;
    const Eigen::Vector4d k = Pa / s;
    const double innovation = y - a.dot(x_);
    nis_sum_ += innovation * innovation / s;
    x_ += k * innovation;
    P_ -= k * Pa.transpose();
    P_ = 0.5 * (P_ + P_.transpose());
    ++count_;
  }

  Eigen::Vector3d hard_iron_uT() const { return x_.head<3>(); }
  // scaled by the misfit where the sphere does not hold (eq. 5.4)
  Eigen::Matrix3d hard_iron_covariance_uT2() const { return misfit_scale() * P_.topLeftCorner<3, 3>(); }
  double worst_sigma_uT() const {
    return std::sqrt(std::max(hard_iron_covariance_uT2().diagonal().maxCoeff(), 0.0));
  }
  // the mean NIS of the readings so far (≈ 1 while the sphere holds)
  double mean_nis() const { return count_ ? nis_sum_ / static_cast<double>(count_) : 1.0; }
  double misfit_scale() const { return std::max(1.0, mean_nis()); }
  // F, from c + |h|²
  double field_uT() const { return std::sqrt(std::max(x_[3] + x_.head<3>().squaredNorm(), 0.0)); }
  long count() const { return count_; }

 private:
  Eigen::Vector4d x_ = Eigen::Vector4d::Zero();
  Eigen::Matrix4d P_ = Eigen::Matrix4d::Zero();
  long count_ = 0;
  double nis_sum_ = 0.0;
};

}  // namespace imucal::filter
