#include "filter/thermal_offset_fit.hpp"

#include <algorithm>
#include <cmath>

#include "filter/robust_constants.hpp"

namespace imucal::filter {

void ThermalOffsetFit::reset(const Prior& prior) {
  prior_ = prior;
  for (int i = 0; i < 3; ++i) {
    state_[i] = Vector2(0.0, prior.slope_radps_per_degC[i]);
    const double sk = prior.slope_sigma_radps_per_degC[i];
    covariance_[i] = Eigen::Vector2d(prior.offset_sigma_radps * prior.offset_sigma_radps, sk * sk).asDiagonal();
  }
  rests_ = 0;
  rest_min_degC_ = rest_max_degC_ = prior.reference_degC;
}

void ThermalOffsetFit::add_rest(const Eigen::Vector3d& mean_radps, double mean_noise_var_radps2,
                                double temperature_degC, double time_s) {
  // the first rest fixes c; the walk runs from there (eq. 6.5)
  const double elapsed_s = rests_ == 0 ? 0.0 : std::max(time_s - last_time_s_, 0.0);
  last_time_s_ = time_s;
  const double walk = prior_.offset_walk_radps_per_sqrt_s;
  // eq. 6.6: the gyro's white noise over the rest and the Earth's rate, which every rest shows in
  // its own projection
  const double var = mean_noise_var_radps2 + robust::kEarthRate_radps * robust::kEarthRate_radps;
  const Eigen::RowVector2d h(1.0, temperature_degC - prior_.reference_degC);
  for (int i = 0; i < 3; ++i) {
    Matrix2& P = covariance_[i];
    P(0, 0) += walk * walk * elapsed_s;
    const double s = h * P * h.transpose() + var;
    const Eigen::Vector2d gain = P * h.transpose() / s;
    state_[i] += gain * (mean_radps[i] - h * state_[i]);
    const Matrix2 a = Matrix2::Identity() - gain * h;  // Joseph form: P stays symmetric, ≥ 0
    P = a * P * a.transpose() + gain * var * gain.transpose();
  }
  if (rests_ == 0) rest_min_degC_ = rest_max_degC_ = temperature_degC;
  rest_min_degC_ = std::min(rest_min_degC_, temperature_degC);
  rest_max_degC_ = std::max(rest_max_degC_, temperature_degC);
  ++rests_;
}

Eigen::Vector3d ThermalOffsetFit::slope_radps_per_degC() const {
  return {state_[0][1], state_[1][1], state_[2][1]};
}

Eigen::Vector3d ThermalOffsetFit::slope_sigma_radps_per_degC() const {
  Eigen::Vector3d sigma;
  for (int i = 0; i < 3; ++i) sigma[i] = std::sqrt(std::max(covariance_[i](1, 1), 0.0));
  return sigma;
}

std::array<bool, 3> ThermalOffsetFit::observable(double fraction) const {
  const Eigen::Vector3d sigma = slope_sigma_radps_per_degC();
  std::array<bool, 3> flags{};
  for (int i = 0; i < 3; ++i)
    flags[static_cast<std::size_t>(i)] = sigma[i] < fraction * prior_.slope_sigma_radps_per_degC[i];
  return flags;
}

}  // namespace imucal::filter
