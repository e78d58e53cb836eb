// The iterated update of an attitude track at the end of its stretch (docs/robust_filter.md
// §3.1–3.4, §4.1): direction fixes (eq. 3.3–3.6) and norm fixes (eq. 4.4, 4.5) compared with
// the stretch integrated at each Gauss–Newton iterate (eq. 3.7), Schmidt's consider update for
// the components that must not move (eq. 3.8), and the Joseph form mapped back to the end of
// the stretch (eq. 3.2). The caller adds the process noise before, and propagates the stretch
// when the update is refused.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <optional>

#include "filter/attitude_track.hpp"
#include "filter/kalman.hpp"
#include "filter/reference_fix.hpp"
#include "filter/robust_constants.hpp"
#include "math/so3.hpp"

namespace imucal::filter {

enum class StretchUpdateResult {
  accepted,
  gated,     // the first iterate's NIS, or the converged iterate's distance from the prior
             // (eq. 3.10), exceeded the gate: nothing changed
  singular,  // the innovation covariance was not positive definite: nothing changed
};

template <int kRef>
struct StretchUpdateOptions {
  TrackNoise noise;
  double chi2_gate = 0.0;   // NIS per direction fix (a norm fix counts half)
  bool with_ref = false;    // r enters the measurement matrix (any reference error estimated)
  // r's components this update must not move (eq. 3.8): their uncertainty still counts
  std::array<bool, kRef> considered{};
};

// start_theta: where the iterations start (the bootstrap's θ, or the track's own).
template <int kParams, int kRef, int kFixes, int kNorms>
StretchUpdateResult iterated_stretch_update(AttitudeTrack<kParams, kRef>& track,
                                            const std::array<DirectionFix, kFixes>& fixes,
                                            const typename AttitudeTrack<kParams, kRef>::Params& start_theta,
                                            const std::array<NormFix, kNorms>& norms,
                                            const StretchUpdateOptions<kRef>& options) {
  using Track = AttitudeTrack<kParams, kRef>;
  using RefModel = ReferenceErrorModel;
  using Preintegration = GyroPreintegration<kParams>;
  using Params = typename Track::Params;
  constexpr int kState = Track::kState;
  constexpr int kRefAt = Track::kRefAt;
  // Augmented error ξ = [δφ at the stretch's start (3), δθ, δr, n: gyro noise on the end
  // attitude (3)] (eq. 3.1)
  constexpr int kAug = kState + 3;
  constexpr int kMeas = 3 * kFixes + kNorms;
  using AugVector = StateVector<kAug>;
  Covariance<kAug> P0 = Covariance<kAug>::Zero();
  P0.template topLeftCorner<kState, kState>() = track.P;
  P0.template bottomRightCorner<3, 3>() =
      Eigen::Matrix3d::Identity() * std::max(track.stretch_noise_var_rad2(options.noise), 1e-18);
  Covariance<kMeas> R = Covariance<kMeas>::Zero();
  for (int k = 0; k < kFixes; ++k)
    R.template block<3, 3>(3 * k, 3 * k) =
        Eigen::Matrix3d::Identity() * (fixes[k].variance * fixes[k].scale->lambda);
  for (int k = 0; k < kNorms; ++k) R(3 * kFixes + k, 3 * kFixes + k) = norms[k].variance;

  AugVector xi = AugVector::Zero();
  xi.template segment<kParams>(3) = start_theta - track.theta;
  const AugVector inverse_prior_sigma = P0.diagonal().unaryExpr(
      [](double var) { return var > 0.0 ? 1.0 / std::sqrt(var) : 0.0; });
  // The stretch at an iterate θ_i: integrated afresh only when θ_i has moved beyond
  // robust::kRelinearise_rad of first-order correction from the last integration.
  Preintegration reference = track.pending;
  Params theta_ref = track.theta;
  if (track.pending_deferred) {
    track.integrate_stretch(start_theta, reference);
    theta_ref = start_theta;
  }
  const auto preintegrate_at = [&](const Params& theta_i, Preintegration& out) {
    const Eigen::Vector3d correction = reference.jacobian() * (theta_i - theta_ref);
    if (correction.norm() > robust::kRelinearise_rad) {
      track.integrate_stretch(theta_i, reference);
      theta_ref = theta_i;
      out = reference;
      return;
    }
    out = reference;
    out.move_first_order(correction);
  };
  Preintegration pre;
  MeasurementMatrix<kMeas, kAug> H;
  StateVector<kMeas> residual;
  Eigen::Matrix<double, kAug, kMeas> PHt;
  Eigen::Matrix<double, kAug, kMeas> K;
  // the end attitude at iterate ξ: R·Exp(δφ0)·ΔR(θ + δθ)·Exp(n)
  const auto end_attitude = [&](const AugVector& x, const Preintegration& p) -> Eigen::Matrix3d {
    return track.R_nav_from_body * so3::exp(x.template head<3>()) * p.delta_R *
           so3::exp(x.template tail<3>());
  };
  // r of an iterate, as the full vector of ReferenceErrorModel
  const auto ref_at = [&](const AugVector& x) {
    RefModel::Params r = RefModel::Params::Zero();
    if constexpr (kRef > 0) r.template head<kRef>() = track.ref + x.template segment<kRef>(kRefAt);
    return r;
  };
  const bool with_ref = options.with_ref;
  H.setZero();
  for (int iteration = 0; iteration < robust::kMaxIterations; ++iteration) {
    preintegrate_at(track.theta + xi.template segment<kParams>(3), pre);
    const Eigen::Matrix3d R_end = end_attitude(xi, pre);
    const Eigen::Matrix<double, 3, kParams> jacobian = pre.jacobian();
    const RefModel::Params r_i = ref_at(xi);
    for (int k = 0; k < kFixes; ++k) {
      // eq. 3.5: u = Exp(−δφ_end)·R_endᵀ v ≈ û + [û]× δφ_end, δφ_end = ΔRᵀ δφ0 + J δθ + n
      const DirectionFix& fix = fixes[k];
      // a field fix depends on r through the hard iron only: without it in r, its row stays 0
      const bool fix_with_ref =
          with_ref && (fix.sensor == ReferenceSensor::accel || kRef > RefModel::kHardIronAt);
      RefModel::Jacobian dv, dx;
      const Eigen::Vector3d v =
          reference_direction(*fix.reference, fix.sensor, r_i, fix_with_ref ? &dv : nullptr);
      const Eigen::Vector3d x =
          fix.rotation * corrected_reading(fix.sensor, r_i, fix.reading, fix_with_ref ? &dx : nullptr);
      const Eigen::Vector3d measured = x.normalized();
      const Eigen::Vector3d predicted = R_end.transpose() * v;
      const Eigen::Matrix3d skew = so3::skew(predicted);
      H.template block<3, 3>(3 * k, 0) = skew * pre.delta_R.transpose();
      H.template block<3, kParams>(3 * k, 3) = skew * jacobian;
      if constexpr (kRef > 0) {
        if (fix_with_ref) {  // eq. 3.6: both the reading and its reference move with r
          H.template block<3, kRef>(3 * k, kRefAt) =
              (R_end.transpose() * dv - RefModel::direction_jacobian(x, fix.rotation * dx))
                  .template leftCols<kRef>();
        }
      }
      H.template block<3, 3>(3 * k, kState) = skew;
      residual.template segment<3>(3 * k) = measured - predicted;
    }
    if constexpr (kRef > 0) {
      for (int k = 0; k < kNorms; ++k) {
        // eq. 4.4 (|f| = g) and eq. 4.5 (|m| = |m at the anchor|)
        const NormFix& fix = norms[k];
        RefModel::Jacobian dx;
        const Eigen::Vector3d x = corrected_reading(fix.sensor, r_i, fix.reading, &dx);
        double value = x.norm();
        Eigen::Matrix<double, 1, RefModel::kParams> row = x.normalized().transpose() * dx;
        if (fix.anchor) {
          RefModel::Jacobian dx0;
          const Eigen::Vector3d x0 = corrected_reading(fix.sensor, r_i, fix.anchor->reading, &dx0);
          value -= x0.norm();
          row -= x0.normalized().transpose() * dx0;
        }
        H.template block<1, kRef>(3 * kFixes + k, kRefAt) = row.template leftCols<kRef>();
        residual[3 * kFixes + k] = fix.target - value;
      }
    }
    PHt = P0.lazyProduct(H.transpose());
    const Covariance<kMeas> S = H.lazyProduct(PHt) + R;
    const std::optional<Covariance<kMeas>> S_inverse = spd_inverse<kMeas>(S);
    if (!S_inverse) return StretchUpdateResult::singular;
    if (iteration == 0) {
      // the innovation against the prior, linearised at the starting iterate
      const StateVector<kMeas> innovation = residual + H * xi;
      const double nis = innovation.dot(*S_inverse * innovation);  // once per fix
      constexpr double kNormsPerFix = static_cast<double>(kNorms) / kFixes;
      for (int k = 0; k < kFixes; ++k)
        fixes[k].scale->observe(nis / kFixes, robust::kDirectionDof + kNormsPerFix, options.chi2_gate);
      if (!(nis <= options.chi2_gate * (kFixes + 0.5 * kNorms))) return StretchUpdateResult::gated;
    }
    K = PHt.lazyProduct(*S_inverse);
    // Schmidt's consider update (eq. 3.8)
    for (int i = 0; i < kRef; ++i)
      if (options.considered[i]) K.row(kRefAt + i).setZero();

    // ξ_{i+1} = K (r_i + H_i ξ_i): the iterated-EKF step from the prior
    const AugVector next = K * (residual + H * xi);
    const double step_in_sigmas =
        (next - xi).cwiseProduct(inverse_prior_sigma).cwiseAbs().maxCoeff();
    xi = next;
    if (iteration > 0 && step_in_sigmas < robust::kConvergedStep_sigma) break;
  }
  // eq. 3.10: the converged θ, as far from the track's prior as the fixes can justify. A linear
  // update moves it by Δθᵀ P_θ⁻¹ Δθ ≤ NIS; an iterate that went much further settled in another
  // basin of a stretch too long for what θ is known to (the attitude wrapped past π).
  {
    const Eigen::LLT<Covariance<kParams>> prior_theta(P0.template block<kParams, kParams>(3, 3));
    if (prior_theta.info() == Eigen::Success) {
      const Params shift = xi.template segment<kParams>(3);
      const double distance = shift.dot(prior_theta.solve(shift));
      if (!(distance <= options.chi2_gate * (kFixes + 0.5 * kNorms))) return StretchUpdateResult::gated;
    }
  }
  // geometry at the converged iterate
  const Params theta_new = track.theta + xi.template segment<kParams>(3);
  track.ref += xi.template segment<kRef>(kRefAt);
  preintegrate_at(theta_new, pre);
  const Eigen::Matrix3d R_end = end_attitude(xi, pre);

  // Joseph form (eq. 3.9), with the gain and linearisation of the last iterate
  const Covariance<kAug> P_aug = joseph_covariance<kAug, kMeas>(P0, PHt, K, H, R);
  // back to [δφ at the end, δθ]: δφ_end = ΔRᵀ δφ0 + J δθ + n
  Eigen::Matrix<double, 3, kAug> end_attitude_row;
  end_attitude_row << pre.delta_R.transpose(), pre.jacobian(),
      Eigen::Matrix<double, 3, kRef>::Zero(), Eigen::Matrix3d::Identity();
  const Covariance<kState> P_end = map_attitude_rows<kState>(P_aug, end_attitude_row);
  track.P = 0.5 * (P_end + P_end.transpose());
  track.theta = theta_new;
  track.R_nav_from_body = so3::orthonormalize(R_end);
  track.clear_pending();
  return StretchUpdateResult::accepted;
}

}  // namespace imucal::filter
