// The reference sensors' own fits, before their errors may enter the attitude tracks
// (docs/robust_filter.md §4.3, §5): the accelerometer's multi-position fit over the static
// poses (eq. 4.8), and the magnetometer's sphere or ellipsoid fit over readings spread on the
// field's sphere (eq. 5.1). With the hard-iron model an ellipsoid fit of the same readings
// judges whether the field is a sphere at all (eq. 5.7). Each decides when its estimate is good enough to hand over (eq.
// 4.9, 5.3); the calibrator then writes it into the tracks. Until then the tracks only consider
// the accelerometer's errors, and the field is no reference. The soft iron is not carried by
// the tracks: once handed over it is a fixed correction of every reading (eq. 5.5), its σ
// added to the field fixes' noise. Not thread-safe; nothing allocates after configure().
#pragma once

#include <Eigen/Core>

#include "filter/accel_pose_fit.hpp"
#include "imucal/filter/calibration.hpp"
#include "filter/hard_iron_sphere_fit.hpp"
#include "filter/soft_iron_ellipsoid_fit.hpp"
#include "filter/reference_error_model.hpp"
#include "imucal/filter/static_pose_set.hpp"

namespace imucal::filter {

class ReferenceErrorFits {
 public:
  using Params = ReferenceErrorModel::Params;
  struct Models {  // what the user estimates
    bool accel = false;
    bool accel_scale = false;
    bool accel_misalignment = false;
    bool mag = false;
    bool soft_iron = false;
  };

  void configure(const Models& models, double gravity_mps2, double gravity_norm_floor_mps2,
                 double initial_accel_scale_sigma, double initial_hard_iron_sigma_uT,
                 double initial_soft_iron_sigma);
  // Starts again from a prior: its accelerometer and magnetometer errors with their σ. A prior
  // that already knows them well enough (a loaded state) counts as handed over. A prior saved
  // after the fits found the accelerometer's scale or the soft iron (prior_found) brings them:
  // they are estimated from the start, and count as found.
  struct Found {
    bool accel_scale = false;
    bool soft_iron = false;
  };
  void reset(const AccelCalibration& accel, const MagCalibration& mag, Found prior_found);
  void reset(const AccelCalibration& accel, const MagCalibration& mag);  // nothing found

  // What a static fix changed: nothing, the pose fit handed over now, or the offsets alone
  // did not fit the poses, so that the scale factors are estimated from now on (eq. 4.10)
  enum class PoseEvent { none, handed_over, scale_found };
  // One static fix's mean accelerometer reading, and the noise variance of that mean; `up` is
  // its gravity direction (unit), for the pose count.
  PoseEvent observe_static_accel(const Eigen::Vector3d& mean_reading_mps2, double mean_noise_var_mps4,
                                 const Eigen::Vector3d& up);
  // What a field reading changed: nothing, the fit handed over now, or the hard-iron model's
  // judge found the field is not a sphere, so that the soft iron is estimated from now on and
  // nothing is handed over any more (eq. 5.7)
  enum class FieldEvent { none, handed_over, soft_iron_found };
  // One magnetometer reading (a sample or a mean) at time_s with its per-axis noise variance,
  // taken by the fits if it has moved on far enough from the last one taken.
  FieldEvent observe_field(const Eigen::Vector3d& mag_uT, double time_s, double noise_var_uT2);

  bool accel_handed_over() const { return accel_handed_over_; }
  bool hard_iron_handed_over() const { return hard_iron_handed_over_; }
  std::size_t poses() const { return poses_.count(); }  // gravity directions 30° apart

  // r as the accelerometer's corrections should see it: `tracks` (the published track's r)
  // with the pose fit's accelerometer errors until they are handed over
  Params correction_ref(const Params& tracks) const;
  const AccelPoseFit& accel_fit() const { return accel_fit_; }
  // the field fit's estimate: the sphere's for the hard-iron model, the ellipsoid's for the
  // soft-iron model (Sm, its σ and the identity otherwise)
  Eigen::Vector3d fit_hard_iron_uT() const;
  Eigen::Matrix3d fit_hard_iron_covariance_uT2() const;
  Eigen::Matrix3d fit_soft_iron() const;
  Eigen::Matrix3d fit_soft_iron_sigma() const;
  double fit_field_uT() const;
  double fit_misfit() const;  // mean NIS (sphere) or normalised residual (ellipsoid), eq. 5.4
  long fit_readings() const;
  // The hard iron as handed over (or as the prior knew it), and its covariance, in the
  // soft-iron-corrected readings the tracks see: Sm⁻¹·h (eq. 5.5).
  const Eigen::Vector3d& handed_hard_iron_uT() const { return handed_hard_iron_uT_; }
  const Eigen::Matrix3d& handed_hard_iron_covariance_uT2() const { return handed_hard_iron_cov_uT2_; }
  // Sm as handed over (the identity for the hard-iron model, and before a handover), its
  // inverse, which corrects every reading once handed over, and the σ of its entries
  const Eigen::Matrix3d& soft_iron() const { return soft_iron_; }
  const Eigen::Matrix3d& soft_iron_inverse() const { return soft_iron_inverse_; }
  const Eigen::Matrix3d& soft_iron_sigma() const { return soft_iron_sigma_; }
  // every reading is corrected by Sm⁻¹ (the soft iron is estimated and handed over)
  bool corrects_soft_iron() const { return models_.soft_iron && hard_iron_handed_over_; }
  // the soft iron is estimated: by the user's choice, or since the judge found it (eq. 5.7)
  bool estimates_soft_iron() const { return models_.soft_iron; }
  // the accelerometer's scale is estimated: by the user's choice, or since its offsets alone
  // did not fit the poses (eq. 4.10)
  bool estimates_accel_scale() const { return models_.accel_scale; }
  bool accel_scale_found() const { return accel_scale_found_; }
  // χ² per pose of the offsets alone when the scale factors were found (eq. 4.10)
  double offsets_alone_misfit() const { return offsets_alone_misfit_; }
  bool soft_iron_found() const { return soft_iron_found_; }
  // the variance a direction of the corrected field keeps from Sm's σ (rad², worst entry)
  double soft_iron_direction_var() const {
    const double worst = soft_iron_sigma_.maxCoeff();
    return worst * worst;
  }

 private:
  Eigen::Matrix3d fit_hard_iron_covariance_uT2(double misfit) const;  // misfit: fit_misfit()
  // the user's models, and the ones estimated now (soft iron found on a hard-iron model)
  Models configured_models_;
  Models models_;
  bool soft_iron_found_ = false;
  bool accel_scale_found_ = false;
  double offsets_alone_misfit_ = 0.0;
  double initial_accel_scale_sigma_ = 0.03;
  double gravity_mps2_ = 9.80665;
  double gravity_norm_floor_mps2_ = 2e-3;
  double initial_hard_iron_sigma_uT_ = 60.0;
  AccelPoseFit accel_fit_;
  StaticPoseSet poses_;
  bool accel_handed_over_ = false;
  double initial_soft_iron_sigma_ = 0.1;
  HardIronSphereFit sphere_fit_;
  SoftIronEllipsoidFit ellipsoid_fit_;
  bool hard_iron_handed_over_ = false;
  Eigen::Vector3d handed_hard_iron_uT_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d handed_hard_iron_cov_uT2_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d soft_iron_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d soft_iron_inverse_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d soft_iron_sigma_ = Eigen::Matrix3d::Zero();
  double last_sphere_sample_time_s_ = -1e300;
  Eigen::Vector3d last_sphere_sample_uT_ = Eigen::Vector3d::Zero();
};

// How far (rad, 1σ) an accelerometer's remaining errors can turn a gravity direction:
// σ_ba/g + σ_ka + σ_ma, each on its worst axis (eq. 4.9)
double accel_direction_sigma_rad(const AccelCalibration& accel, double gravity_mps2, bool with_scale,
                                 bool with_misalignment);

}  // namespace imucal::filter
