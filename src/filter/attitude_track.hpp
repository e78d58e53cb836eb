// One estimate of the robust filter's error state [attitude δφ (3), gyro parameters θ, reference
// errors r] (docs/robust_filter.md §2),
// with the gyro stretch integrated since its last attitude update and the navigation-frame
// directions its fixes are compared with. RobustCalibrator keeps two of them:
//   - the static track takes attitude fixes only in quasi-static intervals, so each of its
//     updates compares the rotation between two static intervals with the gyro integrated in
//     between: the reference of the batch static-to-static fit, free of the errors that
//     accelerometer and magnetometer show while the device moves;
//   - the bootstrap track also takes magnetic fixes while moving (and gravity fixes at brief
//     stops). Those are biased by ~1 % on hand-held motion, so nothing of theirs reaches the
//     published estimate: the bootstrap only supplies the point where the static track's
//     iterated update starts, so that a long stretch with large initial errors does not wrap
//     past π.
// A track owns its stretch: ticks are appended, integrated at any θ, and propagated into the
// state (eq. 3.2); its updates are in stretch_update.hpp and zero_rate_update.hpp, and the
// calibrator decides which fixes each track takes. Not thread-safe.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "filter/gyro_error_model.hpp"
#include "filter/gyro_preintegration.hpp"
#include "filter/kalman.hpp"
#include "filter/reference_error_model.hpp"
#include "filter/robust_constants.hpp"
#include "math/so3.hpp"

namespace imucal::filter {

struct GyroTick {
  Eigen::Vector3d gyro_radps;  // mean measured rate over the tick, body
  double dt_s;
};

// A reference direction in the track's navigation frame, kept as the reading it was taken from
// (eq. 3.4): v(r) = R_nav_from_anchor · x(r)/|x(r)|, with x the reading corrected by the
// current reference errors, so that v follows every later estimate of them.
struct NavDirection {
  Eigen::Matrix3d R_nav_from_anchor = Eigen::Matrix3d::Identity();
  Eigen::Vector3d reading = Eigen::Vector3d::UnitZ();  // raw, in the body at the anchor
};

// The noise a track's state gains with time and with the stretch.
struct TrackNoise {
  double offset_random_walk_radps_per_sqrt_s = 0.0;  // the gyro offset's drift
  double rate_model_error = 0.0;  // attitude error per radian turned, beyond the gyro's noise
  // the thermal slope's σ the ticks were corrected with (zero without a temperature), and the
  // sensor's temperature now (eq. 6.7)
  Eigen::Vector3d offset_slope_sigma_radps_per_degC = Eigen::Vector3d::Zero();
  double temperature_degC = 0.0;
};

// kRef: 0 when no reference error is estimated (the state is then [δφ, δθ] only), else the
// leading kRef components of ReferenceErrorModel's r (kAccelParams, kDiagonalParams or kParams).
template <int kParams, int kRef>
struct AttitudeTrack {
  static constexpr int kAttitude = 0;  // δφ, rad, body frame at the stretch's end
  static constexpr int kParamsAt = 3;  // δθ, GyroErrorModel's units
  static constexpr int kRefAt = 3 + kParams;  // δr, ReferenceErrorModel's units
  static constexpr int kRefParams = kRef;
  static constexpr int kState = 3 + kParams + kRefParams;
  using Params = typename GyroErrorModel<kParams>::Params;
  using RefParams = Eigen::Matrix<double, kRef, 1>;

  Params theta = Params::Zero();
  RefParams ref = RefParams::Zero();
  Covariance<kState> P = Covariance<kState>::Zero();
  Eigen::Matrix3d R_nav_from_body = Eigen::Matrix3d::Identity();  // at the last update
  bool attitude_valid = false;
  NavDirection gravity_nav;  // "up"
  NavDirection mag_nav;
  bool has_gravity_nav = false;
  bool has_mag_nav = false;

  GyroPreintegration<kParams> pending;  // motion since the last attitude update, with theta
  std::vector<GyroTick> pending_ticks;  // the same stretch's ticks (reserved; no growth)
  bool pending_overflow = false;        // too long to keep: updates fall back to one step
  bool pending_deferred = false;        // pending holds noise, duration and angle only
  double last_process_noise_time_s = 0.0;
  double last_process_noise_temperature_degC = 0.0;
  std::uint64_t segment_updates = 0;    // accepted attitude updates that spanned motion

  void clear_pending() {
    pending.reset();
    pending_ticks.clear();
    pending_overflow = false;
    pending_deferred = false;
  }
  // Appends ticks to the stretch, integrated at theta. defer (a fresh stretch only): keep only
  // noise, duration and angle for now, the geometry at its first use (ensure_integrated or an
  // update that integrates it elsewhere). Past robust::kMaxPendingTicks only the running
  // preintegration is kept. Nothing happens without an attitude.
  void append(const GyroTick* ticks, int count, double gyro_noise_var_radps2, bool defer = false) {
    if (!attitude_valid) return;
    if (defer && pending_ticks.empty()) pending_deferred = true;
    if (!defer) ensure_integrated();
    for (int i = 0; i < count; ++i) {
      if (pending_ticks.size() >= robust::kMaxPendingTicks) {
        ensure_integrated();
        pending_overflow = true;
      }
      if (pending_deferred)
        pending.accumulate(theta, ticks[i].gyro_radps, ticks[i].dt_s, gyro_noise_var_radps2);
      else
        pending.integrate(theta, ticks[i].gyro_radps, ticks[i].dt_s, gyro_noise_var_radps2);
      if (!pending_overflow) pending_ticks.push_back(ticks[i]);
    }
  }
  // a deferred stretch integrated at theta
  void ensure_integrated() {
    if (!pending_deferred) return;
    GyroPreintegration<kParams> full;
    pending_deferred = false;  // integrate_stretch reads the ticks, not the running state
    integrate_stretch(theta, full);
    pending.delta_R = full.delta_R;
    pending.start_frame_jacobian = full.start_frame_jacobian;
  }
  // the stretch integrated at another θ: afresh from its ticks, or to first order where only
  // the running preintegration is left (eq. 3.2)
  void integrate_stretch(const Params& at_theta, GyroPreintegration<kParams>& out) const {
    if (pending_overflow) {
      out = pending;
      out.move_first_order(pending.jacobian() * (at_theta - theta));
      return;
    }
    out.reset();
    for (const GyroTick& t : pending_ticks) out.integrate(at_theta, t.gyro_radps, t.dt_s, 0.0);
    out.noise_var_rad2 = pending.noise_var_rad2;
  }
  // the stretch's attitude noise (rad²): gyro white noise, plus the model error that grows
  // with the angle turned (systematic, so it adds up linearly rather than as a random walk)
  double stretch_noise_var_rad2(const TrackNoise& noise) const {
    const double model_rad = noise.rate_model_error * pending.rotation_rad;
    return pending.noise_var_rad2 + model_rad * model_rad;
  }
  // the offset's random walk since the last call (eq. 6.2), and what the thermal slope's error
  // moved it by as the temperature changed (eq. 6.7)
  void add_process_noise(double now_s, const TrackNoise& noise) {
    const double elapsed_s = now_s - last_process_noise_time_s;
    const double warmed_degC = noise.temperature_degC - last_process_noise_temperature_degC;
    last_process_noise_time_s = now_s;
    last_process_noise_temperature_degC = noise.temperature_degC;
    if constexpr (GyroErrorModel<kParams>::kHasBias) {
      const double q = noise.offset_random_walk_radps_per_sqrt_s;
      constexpr int at = kParamsAt + GyroErrorModel<kParams>::kBiasIndex;
      for (int i = 0; i < 3; ++i) {
        const double thermal = noise.offset_slope_sigma_radps_per_degC[i] * warmed_degC;
        P(at + i, at + i) += q * q * std::max(elapsed_s, 0.0) + thermal * thermal;
      }
    }
  }
  // the offset's estimate moved (the ticks' thermal correction changed, eq. 6.8)
  void shift_offset(const Eigen::Vector3d& delta_radps) {
    if constexpr (GyroErrorModel<kParams>::kHasBias)
      theta.template segment<3>(GyroErrorModel<kParams>::kBiasIndex) += delta_radps;
  }
  // The stretch carried into the state without a fix: δφ⁺ = ΔRᵀ δφ + J δθ + noise, so
  // P ← F P Fᵀ with F = [ΔRᵀ J 0; 0 I] (eq. 3.2); the stretch is then empty.
  void propagate(double now_s, const TrackNoise& noise) {
    add_process_noise(now_s, noise);
    ensure_integrated();
    if (attitude_valid && pending.duration_s > 0.0) {
      Eigen::Matrix<double, 3, kState> attitude_row;
      attitude_row << pending.delta_R.transpose(), pending.jacobian(),
          Eigen::Matrix<double, 3, kRefParams>::Zero();
      P = map_attitude_rows<kState>(P, attitude_row);
      P.template topLeftCorner<3, 3>().diagonal().array() += stretch_noise_var_rad2(noise);
      R_nav_from_body = so3::orthonormalize(R_nav_from_body * pending.delta_R);
    }
    clear_pending();
  }
  // forget the attitude (and the stretch), keep the parameters
  void drop_attitude() {
    attitude_valid = false;
    has_gravity_nav = false;
    has_mag_nav = false;
    R_nav_from_body.setIdentity();
    P.template topRows<3>().setZero();
    P.template leftCols<3>().setZero();
    clear_pending();
  }
};

}  // namespace imucal::filter
