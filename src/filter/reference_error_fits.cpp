#include "imucal/filter/reference_error_fits.hpp"

#include <algorithm>
#include <cmath>

#include "imucal/filter/robust_constants.hpp"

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
                                   double gravity_norm_floor_mps2, double initial_hard_iron_sigma_uT) {
  models_ = models;
  gravity_mps2_ = gravity_mps2;
  gravity_norm_floor_mps2_ = gravity_norm_floor_mps2;
  initial_hard_iron_sigma_uT_ = initial_hard_iron_sigma_uT;
}

void ReferenceErrorFits::reset(const AccelCalibration& accel, const MagCalibration& mag) {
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
  hard_iron_handed_over_ =
      models_.mag && mag.hard_iron_sigma_uT.maxCoeff() <= robust::kHardIronHandover * std::max(mag.field_uT, 1.0);
  handed_hard_iron_uT_ = mag.hard_iron_uT;
  handed_hard_iron_cov_uT2_ = mag.hard_iron_sigma_uT.cwiseProduct(mag.hard_iron_sigma_uT).asDiagonal();
  last_sphere_sample_time_s_ = -1e300;
}

bool ReferenceErrorFits::observe_static_accel(const Eigen::Vector3d& mean_reading_mps2,
                                              double mean_noise_var_mps4, const Eigen::Vector3d& up) {
  poses_.observe(up);
  if (!models_.accel || accel_handed_over_) return false;
  accel_fit_.add(mean_reading_mps2, mean_noise_var_mps4);
  const int needed = models_.accel_misalignment
                         ? robust::kPosesForAccelFull
                         : (models_.accel_scale ? robust::kPosesForAccelScale : robust::kPosesForAccelBias);
  if (static_cast<int>(poses_.count()) < needed) return false;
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
    return false;
  accel_handed_over_ = true;
  return true;
}

bool ReferenceErrorFits::observe_field(const Eigen::Vector3d& mag_uT, double time_s, double noise_var_uT2) {
  if (!models_.mag || hard_iron_handed_over_) return false;
  if (time_s - last_sphere_sample_time_s_ < 1.0 / robust::kSphereSampleRate_hz) return false;
  // eq. 5.1 takes m̄ as exact: readings closer together than many times their noise would fit
  // the noise itself (a tiny sphere about a resting reading, with a tiny σ). Only readings
  // that have moved on by robust::kSphereSpacing of the field enter.
  const double spacing_uT =
      std::max(robust::kSphereSpacing * mag_uT.norm(), robust::kSphereSpacingNoises * std::sqrt(noise_var_uT2));
  if (sphere_fit_.count() > 0 && (mag_uT - last_sphere_sample_uT_).norm() < spacing_uT) return false;
  last_sphere_sample_time_s_ = time_s;
  last_sphere_sample_uT_ = mag_uT;
  // the detector's noise until it has seen enough blocks may be far too small: the floor keeps
  // the first samples from being taken as exact
  const double floor_uT = robust::kFieldNormFloor * mag_uT.norm();
  sphere_fit_.add(mag_uT, noise_var_uT2 + floor_uT * floor_uT);
  if (sphere_fit_.count() < robust::kHardIronHandoverSamples ||
      sphere_fit_.worst_sigma_uT() > robust::kHardIronHandover * sphere_fit_.field_uT())
    return false;
  handed_hard_iron_uT_ = sphere_fit_.hard_iron_uT();
  handed_hard_iron_cov_uT2_ = sphere_fit_.hard_iron_covariance_uT2();
  hard_iron_handed_over_ = true;
  return true;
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
