#include "filter/reference_error_fits.hpp"

#include <algorithm>
#include <cmath>

#include "filter/robust_constants.hpp"

namespace imucal::filter {

namespace {
using Ref = ReferenceErrorModel;
}  // namespace

double accel_direction_sigma_rad(const AccelCalibration& a, double gravity_mps2, bool with_scale,
                                 bool with_misalignment) {
  Eigen::Matrix3d off = a.matrix_sigma;
  off.diagonal().setZero();
  return a.bias_sigma_mps2.maxCoeff() / gravity_mps2 + (with_scale ? a.scale_sigma.maxCoeff() : 0.0) +
         (with_misalignment ? off.maxCoeff() : 0.0);
}

void ReferenceErrorFits::configure(const Models& models, double gravity_mps2,
                                   double gravity_norm_floor_mps2, double initial_accel_scale_sigma,
                                   double initial_hard_iron_sigma_uT, double initial_soft_iron_sigma) {
  initial_accel_scale_sigma_ = initial_accel_scale_sigma;
  configured_models_ = models;
  configured_models_.soft_iron = models.mag && models.soft_iron;
  models_ = configured_models_;
  initial_soft_iron_sigma_ = initial_soft_iron_sigma;
  gravity_mps2_ = gravity_mps2;
  gravity_norm_floor_mps2_ = gravity_norm_floor_mps2;
  initial_hard_iron_sigma_uT_ = initial_hard_iron_sigma_uT;
}

void ReferenceErrorFits::reset(const AccelCalibration& accel, const MagCalibration& mag) {
  reset(accel, mag, Found{});
}

void ReferenceErrorFits::reset(const AccelCalibration& accel, const MagCalibration& mag, Found prior_found) {
  models_ = configured_models_;
  accel_scale_found_ = models_.accel && !models_.accel_scale && prior_found.accel_scale;
  offsets_alone_misfit_ = 0.0;
  soft_iron_found_ = models_.mag && !models_.soft_iron && prior_found.soft_iron;
  models_.accel_scale = models_.accel_scale || accel_scale_found_;
  models_.soft_iron = models_.soft_iron || soft_iron_found_;
  ellipsoid_fit_.set_solve_every(models_.soft_iron ? SoftIronEllipsoidFit::kSolveEvery : robust::kSoftIronJudgeEvery);
  // the pose fit's prior: the estimated components of the accelerometer, the rest held
  Params prior = Params::Zero();
  Params sigma = Params::Zero();
  for (int i = 0; i < 3; ++i) {
    if (models_.accel) {
      prior[Ref::kAccelBiasAt + i] = accel.bias_mps2[i];
      sigma[Ref::kAccelBiasAt + i] = accel.bias_sigma_mps2[i];
    }
    if (models_.accel_scale) {
      prior[Ref::kAccelScaleAt + i] = accel.matrix(i, i) - 1.0;
      sigma[Ref::kAccelScaleAt + i] = accel.scale_sigma[i];
    }
    if (models_.accel_misalignment) {
      const int row = Ref::misalignment_row(i), col = Ref::misalignment_col(i);
      prior[Ref::kAccelMisalignmentAt + i] = accel.matrix(row, col);
      sigma[Ref::kAccelMisalignmentAt + i] = accel.matrix_sigma(row, col);
    }
  }
  accel_fit_.reset(prior, sigma, gravity_mps2_, gravity_norm_floor_mps2_);
  poses_.clear();
  accel_handed_over_ = models_.accel && accel_direction_sigma_rad(accel, gravity_mps2_, models_.accel_scale,
                                                                  models_.accel_misalignment) <= robust::kAccelHandover_rad;
  sphere_fit_.reset(initial_hard_iron_sigma_uT_);
  ellipsoid_fit_.reset(initial_hard_iron_sigma_uT_, initial_soft_iron_sigma_);
  // a prior that knows the hard iron (and the soft iron) well enough: no fit first
  hard_iron_handed_over_ =
      models_.mag && mag.hard_iron_sigma_uT.maxCoeff() <= robust::kHardIronHandover * std::max(mag.field_uT, 1.0) &&
      (!models_.soft_iron || mag.soft_iron_sigma.maxCoeff() <= robust::kSoftIronHandover);
  soft_iron_ = models_.soft_iron ? mag.soft_iron : Eigen::Matrix3d::Identity();
  soft_iron_sigma_ = models_.soft_iron ? mag.soft_iron_sigma : Eigen::Matrix3d::Zero();
  soft_iron_inverse_ = soft_iron_.inverse();
  handed_hard_iron_uT_ = soft_iron_inverse_ * mag.hard_iron_uT;
  handed_hard_iron_cov_uT2_ = soft_iron_inverse_ *
                              Eigen::Matrix3d(mag.hard_iron_sigma_uT.cwiseProduct(mag.hard_iron_sigma_uT).asDiagonal()) *
                              soft_iron_inverse_.transpose();
  if (!hard_iron_handed_over_) {  // the fit's corrections start at the identity
    soft_iron_.setIdentity();
    soft_iron_inverse_.setIdentity();
    soft_iron_sigma_.setZero();
  }
  last_sphere_sample_time_s_ = -1e300;
}

ReferenceErrorFits::PoseEvent ReferenceErrorFits::observe_static_accel(const Eigen::Vector3d& mean_reading_mps2,
                                                                       double mean_noise_var_mps4,
                                                                       const Eigen::Vector3d& up) {
  poses_.observe(up);
  if (!models_.accel || accel_handed_over_) return PoseEvent::none;
  accel_fit_.add(mean_reading_mps2, mean_noise_var_mps4);
  const int needed = models_.accel_misalignment
                         ? robust::kPosesForAccelFull
                         : (models_.accel_scale ? robust::kPosesForAccelScale : robust::kPosesForAccelBias);
  if (static_cast<int>(poses_.count()) < needed) return PoseEvent::none;
  if (accel_fit_.normalised_residual() > robust::kPoseMisfitHandover) {
    // eq. 4.10: the offsets alone do not explain the poses; the scale factors are the next
    // errors an accelerometer has, so they are estimated from here on
    if (models_.accel_scale) return PoseEvent::none;
    models_.accel_scale = true;
    accel_scale_found_ = true;
    offsets_alone_misfit_ = accel_fit_.normalised_residual();
    for (int i = 0; i < 3; ++i) accel_fit_.release(Ref::kAccelScaleAt + i, initial_accel_scale_sigma_);
    return PoseEvent::scale_found;
  }
  if (!models_.accel_scale && static_cast<int>(poses_.count()) < robust::kPosesForAccelBiasHandover)
    return PoseEvent::none;
  AccelCalibration fitted;
  for (int i = 0; i < 3; ++i) {
    fitted.bias_sigma_mps2[i] = accel_fit_.sigma(Ref::kAccelBiasAt + i);
    fitted.scale_sigma[i] = accel_fit_.sigma(Ref::kAccelScaleAt + i);
  }
  for (int k = 0; k < 3; ++k)
    fitted.matrix_sigma(Ref::misalignment_row(k), Ref::misalignment_col(k)) =
        accel_fit_.sigma(Ref::kAccelMisalignmentAt + k);
  if (accel_direction_sigma_rad(fitted, gravity_mps2_, models_.accel_scale, models_.accel_misalignment) >
      robust::kAccelHandover_rad)
    return PoseEvent::none;
  accel_handed_over_ = true;
  return PoseEvent::handed_over;
}

ReferenceErrorFits::FieldEvent ReferenceErrorFits::observe_field(const Eigen::Vector3d& mag_uT, double time_s,
                                                                 double noise_var_uT2) {
  // once handed over, only the hard-iron model's judge still takes readings
  const bool judging = !models_.soft_iron;
  if (!models_.mag || (hard_iron_handed_over_ && !judging)) return FieldEvent::none;
  if (time_s - last_sphere_sample_time_s_ < 1.0 / robust::kSphereSampleRate_hz) return FieldEvent::none;
  // eq. 5.1 takes m̄ as exact: readings closer together than many times their noise would fit
  // the noise itself (a tiny sphere about a resting reading, with a tiny σ). Only readings
  // that have moved on by robust::kSphereSpacing of the field enter.
  const double spacing_uT =
      std::max(robust::kSphereSpacing * mag_uT.norm(), robust::kSphereSpacingNoises * std::sqrt(noise_var_uT2));
  if (ellipsoid_fit_.count() > 0 && (mag_uT - last_sphere_sample_uT_).norm() < spacing_uT) return FieldEvent::none;
  last_sphere_sample_time_s_ = time_s;
  last_sphere_sample_uT_ = mag_uT;
  // the detector's noise until it has seen enough blocks may be far too small: the floor keeps
  // the first samples from being taken as exact
  const double floor_uT = robust::kFieldNormFloor * mag_uT.norm();
  // the soft-iron model's fit; for the hard-iron model, the judge of its sphere (eq. 5.7)
  ellipsoid_fit_.add(mag_uT, noise_var_uT2, floor_uT);
  if (judging) {
    if (ellipsoid_fit_.solved_at_last_reading() && ellipsoid_fit_.count() >= robust::kHardIronHandoverSamples &&
        ellipsoid_fit_.soft_iron_sigma().maxCoeff() <= robust::kSoftIronJudged &&
        ellipsoid_fit_.roundness_chi2() > robust::kSoftIronFoundChi2) {
      // The field is an ellipsoid: what the sphere handed over is wrong, and so is all the
      // field taught the tracks. The soft iron is estimated from here on, from the readings
      // the judge has kept; the field is no reference until that fit hands over.
      soft_iron_found_ = true;
      models_.soft_iron = true;
      ellipsoid_fit_.set_solve_every(SoftIronEllipsoidFit::kSolveEvery);
      hard_iron_handed_over_ = false;
      return FieldEvent::soft_iron_found;
    }
    if (hard_iron_handed_over_) return FieldEvent::none;
    sphere_fit_.add(mag_uT, noise_var_uT2 + floor_uT * floor_uT);
  } else if (!ellipsoid_fit_.solved_at_last_reading()) {
    return FieldEvent::none;  // nothing new to hand over
  }
  // eq. 5.3: known to a share of the field, from enough readings, and the model fits them
  // (eq. 5.4); the soft iron known to kSoftIronHandover
  // the misfit is a pass over the readings kept: taken once, for the covariance and the test
  const double misfit = fit_misfit();
  const Eigen::Matrix3d hard_iron_cov = fit_hard_iron_covariance_uT2(misfit);
  if (fit_readings() < robust::kHardIronHandoverSamples ||
      std::sqrt(hard_iron_cov.diagonal().maxCoeff()) > robust::kHardIronHandover * fit_field_uT() ||
      misfit > robust::kFieldMisfitHandover)
    return FieldEvent::none;
  if (models_.soft_iron) {
    const Eigen::Matrix3d sigma = ellipsoid_fit_.soft_iron_sigma();
    if (sigma.maxCoeff() > robust::kSoftIronHandover) return FieldEvent::none;
    soft_iron_ = ellipsoid_fit_.soft_iron();
    soft_iron_sigma_ = sigma;
    soft_iron_inverse_ = soft_iron_.inverse();
  }
  // in the corrected readings Sm⁻¹·m̄ = m + Sm⁻¹·h (eq. 5.5)
  handed_hard_iron_uT_ = soft_iron_inverse_ * fit_hard_iron_uT();
  handed_hard_iron_cov_uT2_ = soft_iron_inverse_ * hard_iron_cov * soft_iron_inverse_.transpose();
  hard_iron_handed_over_ = true;
  return FieldEvent::handed_over;
}

Eigen::Vector3d ReferenceErrorFits::fit_hard_iron_uT() const {
  return models_.soft_iron ? ellipsoid_fit_.hard_iron_uT() : sphere_fit_.hard_iron_uT();
}
Eigen::Matrix3d ReferenceErrorFits::fit_hard_iron_covariance_uT2() const {
  return fit_hard_iron_covariance_uT2(fit_misfit());
}
Eigen::Matrix3d ReferenceErrorFits::fit_hard_iron_covariance_uT2(double misfit) const {
  if (models_.soft_iron) return ellipsoid_fit_.hard_iron_covariance_uT2();
  // scaled by the larger misfit (eq. 5.4), not only by the innovations' mean
  return sphere_fit_.hard_iron_covariance_uT2() * (std::max(1.0, misfit) / sphere_fit_.misfit_scale());
}
Eigen::Matrix3d ReferenceErrorFits::fit_soft_iron() const {
  return models_.soft_iron ? ellipsoid_fit_.soft_iron() : Eigen::Matrix3d::Identity();
}
Eigen::Matrix3d ReferenceErrorFits::fit_soft_iron_sigma() const {
  return models_.soft_iron ? ellipsoid_fit_.soft_iron_sigma() : Eigen::Matrix3d::Zero();
}
double ReferenceErrorFits::fit_field_uT() const {
  return models_.soft_iron ? ellipsoid_fit_.field_uT() : sphere_fit_.field_uT();
}
double ReferenceErrorFits::fit_misfit() const {
  if (models_.soft_iron) return ellipsoid_fit_.normalised_residual();
  // the innovations' mean stays low while the prior dominates the first of them; the residual
  // of the sphere now, over the readings the judge keeps, does not (eq. 5.4)
  return std::max(sphere_fit_.mean_nis(),
                  ellipsoid_fit_.sphere_residual(sphere_fit_.hard_iron_uT(), sphere_fit_.field_uT()));
}
long ReferenceErrorFits::fit_readings() const {
  return models_.soft_iron ? ellipsoid_fit_.count() : sphere_fit_.count();
}

ReferenceErrorFits::Params ReferenceErrorFits::correction_ref(const Params& tracks) const {
  Params r = tracks;
  if (models_.accel && !accel_handed_over_) {
    const Params& fit = accel_fit_.estimate();
    r.segment<6>(Ref::kAccelBiasAt) = fit.segment<6>(Ref::kAccelBiasAt);
    r.segment<3>(Ref::kAccelMisalignmentAt) = fit.segment<3>(Ref::kAccelMisalignmentAt);
  }
  return r;
}

}  // namespace imucal::filter
