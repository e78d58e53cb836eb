// A multi-position fit of the accelerometer's errors, with its covariance
// (docs/robust_filter.md §4.3). At rest the specific force is gravity, so in every pose
//     |f(r)| = |Sa⁻¹·(ā − ba)| = g                                   (eq. 4.4)
// and a set of poses in enough directions determines ba, Sa. The fit is a Gauss–Newton
// solution of all the poses seen so far, regularised by the prior (eq. 4.8), solved again at
// every new pose from the last solution; its covariance is scaled by the misfit where the poses
// do not fit the model (eq. 4.10). It needs no attitude and no gyro, so its estimate
// carries no correlation with the gyro's parameters: it can be handed to the attitude tracks as
// their prior (eq. 4.9). Fixes of one rest are merged into one pose. Not thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "filter/reference_error_model.hpp"

namespace imucal::filter {

class AccelPoseFit {
 public:
  using Params = ReferenceErrorModel::Params;
  using Covariance = Eigen::Matrix<double, ReferenceErrorModel::kParams, ReferenceErrorModel::kParams>;
  // merged into the previous pose when this close in direction (the same rest)
  static constexpr double kMergeAngle_rad = 0.01;
  static constexpr std::size_t kMaxPoses = 512;  // beyond: merged into the nearest pose

  // prior mean and 1-σ per component of r; a σ of 0 holds that component at its prior
  // (the hard iron's components always are); norm_floor_mps2: the irreducible error of |f| at
  // rest (eq. 4.4)
  void reset(const Params& prior, const Params& prior_sigma, double gravity_mps2,
             double norm_floor_mps2);

  // one static fix: the mean reading (m/s²) and the noise variance of that mean per axis
  void add(const Eigen::Vector3d& mean_reading_mps2, double mean_noise_var_mps4);
  // Estimates a component held so far at its prior mean, from now on with this prior σ; the
  // poses seen so far are solved again.
  void release(int component, double prior_sigma);

  const Params& estimate() const { return estimate_; }
  const Covariance& covariance() const { return covariance_; }
  double sigma(int component) const;
  std::size_t poses() const { return poses_.size(); }
  // Σ residual²/variance over the poses at the estimate, per pose (≈ 1 when the model holds)
  double normalised_residual() const { return normalised_residual_; }

 private:
  struct Pose {
    Eigen::Vector3d weighted_sum = Eigen::Vector3d::Zero();  // Σ w·ā
    double weight = 0.0;                                     // Σ w, w = 1/noise variance
    Eigen::Vector3d mean() const { return weighted_sum / weight; }
    double norm_var(double floor_mps2) const { return 1.0 / weight + floor_mps2 * floor_mps2; }
  };
  void solve();

  Params prior_ = Params::Zero();
  Params prior_information_ = Params::Zero();  // 1/σ², 0 where held
  Eigen::Matrix<bool, ReferenceErrorModel::kParams, 1> estimated_ =
      Eigen::Matrix<bool, ReferenceErrorModel::kParams, 1>::Constant(false);
  double gravity_mps2_ = 9.80665;
  double norm_floor_mps2_ = 2e-3;
  std::vector<Pose> poses_;
  Params estimate_ = Params::Zero();
  Covariance covariance_ = Covariance::Zero();
  double normalised_residual_ = 0.0;
};

}  // namespace imucal::filter
