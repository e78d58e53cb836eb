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
// Plain data; the calibrator owns the logic. Not thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "imucal/filter/gyro_error_model.hpp"
#include "imucal/filter/gyro_preintegration.hpp"
#include "imucal/filter/kalman.hpp"
#include "imucal/filter/reference_error_model.hpp"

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

// kRef: 0 when no reference error is estimated (the state is then [δφ, δθ] only), else the
// leading kRef components of ReferenceErrorModel's r (kDiagonalParams or kParams).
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
  std::uint64_t segment_updates = 0;    // accepted attitude updates that spanned motion

  void clear_pending() {
    pending.reset();
    pending_ticks.clear();
    pending_overflow = false;
    pending_deferred = false;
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
