// The zero-rate update of an attitude track (docs/robust_filter.md eq. 6.1): at rest the gyro
// reads its offset, m̄ = b + noise, an exact linear observation of b. (Written as
// 0 = W·m̄ − W·b instead, the update would pull W towards 0, since the noise of m̄ then scales
// with W.) The caller adds the process noise before.
#pragma once

#include <Eigen/Core>

#include "filter/attitude_track.hpp"
#include "filter/gyro_error_model.hpp"
#include "filter/kalman.hpp"
#include "filter/robust_constants.hpp"
#include "math/so3.hpp"

namespace imucal::filter {

// mean_gyro_radps: the mean of `count` resting gyro samples, each of noise variance
// gyro_noise_var_radps2. Returns the update's outcome; a refused update changes nothing.
template <int kParams, int kRef>
UpdateOutcome zero_rate_update(AttitudeTrack<kParams, kRef>& track, const Eigen::Vector3d& mean_gyro_radps,
                               double count, double gyro_noise_var_radps2, double gate) {
  using Model = GyroErrorModel<kParams>;
  using Track = AttitudeTrack<kParams, kRef>;
  constexpr int kState = Track::kState;
  MeasurementMatrix<3, kState> H = MeasurementMatrix<3, kState>::Zero();
  H.template middleCols<kParams>(Track::kParamsAt) = Model::bias_jacobian();
  const StateVector<3> innovation = mean_gyro_radps - Model::bias(track.theta);
  const double var =
      gyro_noise_var_radps2 / count + robust::kZeroRateFloor_radps * robust::kZeroRateFloor_radps;
  const Covariance<3> R = Covariance<3>::Identity() * var;
  StateVector<kState> error = StateVector<kState>::Zero();
  const UpdateOutcome outcome = joseph_update<kState, 3>(error, track.P, innovation, H, R, gate);
  if (!outcome.applied) return outcome;
  if (track.attitude_valid)
    track.R_nav_from_body = track.R_nav_from_body * so3::exp(error.template head<3>());
  track.theta += error.template segment<kParams>(Track::kParamsAt);
  track.ref += error.template segment<kRef>(Track::kRefAt);
  return outcome;
}

}  // namespace imucal::filter
