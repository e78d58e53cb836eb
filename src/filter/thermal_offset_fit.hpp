// The gyro offset as a function of the sensor's temperature (docs/robust_filter.md §6.1): per
// axis, b(T) = c + k·(T − T_ref), with c a random walk (the offset's drift that temperature does
// not explain) and k the thermal slope. A two-state Kalman filter per axis, fed the gyro's raw
// mean over each rest: there the gyro reads b(T) plus its noise and the Earth's rate in some
// unknown projection (eq. 6.5, 6.6). The calibrator removes k̂·(T − T_ref) from every gyro tick
// and keeps k's uncertainty in its offset's process noise (eq. 6.7), so that an offset learnt
// at one temperature follows the sensor as it warms. Not thread-safe; nothing allocates.
#pragma once

#include <Eigen/Core>
#include <array>

namespace imucal::filter {

class ThermalOffsetFit {
 public:
  struct Prior {
    double reference_degC = 0.0;  // T_ref: where c is the offset
    Eigen::Vector3d slope_radps_per_degC = Eigen::Vector3d::Zero();
    Eigen::Vector3d slope_sigma_radps_per_degC = Eigen::Vector3d::Zero();
    double offset_sigma_radps = 0.1;      // of c
    double offset_walk_radps_per_sqrt_s = 0.0;  // c's random walk
  };

  // Starts afresh: no rest seen, k at its prior.
  void reset(const Prior& prior);

  // One rest: the raw gyro mean over it (rad/s), the variance of that mean from the gyro's
  // white noise, its mean temperature and the time (s) at its end.
  void add_rest(const Eigen::Vector3d& mean_radps, double mean_noise_var_radps2, double temperature_degC,
                double time_s);

  double reference_degC() const { return prior_.reference_degC; }
  Eigen::Vector3d slope_radps_per_degC() const;
  Eigen::Vector3d slope_sigma_radps_per_degC() const;
  // per axis: the rests have pinned the slope down to a share of its prior σ
  std::array<bool, 3> observable(double fraction) const;
  int rests() const { return rests_; }
  double rest_min_degC() const { return rest_min_degC_; }
  double rest_max_degC() const { return rest_max_degC_; }

 private:
  using Vector2 = Eigen::Vector2d;  // [c, k]
  using Matrix2 = Eigen::Matrix2d;

  Prior prior_;
  std::array<Vector2, 3> state_{};
  std::array<Matrix2, 3> covariance_{};
  double last_time_s_ = 0.0;
  int rests_ = 0;
  double rest_min_degC_ = 0.0;
  double rest_max_degC_ = 0.0;
};

}  // namespace imucal::filter
