// The magnetic disturbance gates' references (docs/robust_filter.md §4.2): the field's strength
// and its dip to gravity at the first fixes that served, kept as raw readings so that they
// follow every later estimate of the reference errors r. A field fix whose strength or dip
// differs from them by more than the configured gate, widened by the slack that r's own
// uncertainty allows, is taken as disturbed. Not thread-safe.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "filter/reference_error_model.hpp"

namespace imucal::filter {

class DisturbanceGates {
 public:
  using RefParams = ReferenceErrorModel::Params;

  bool has_strength_reference() const { return has_strength_; }
  // the first reading offered becomes the strength reference; later ones are ignored
  void offer_strength_reference(const Eigen::Vector3d& mag_reading_uT) {
    if (has_strength_) return;
    strength_reading_uT_ = mag_reading_uT;
    has_strength_ = true;
  }
  // the reference strength with r's hard iron removed; 0 before there is a reference
  double reference_strength_uT(const RefParams& r) const {
    return has_strength_ ? ReferenceErrorModel::field(r, strength_reading_uT_).norm() : 0.0;
  }
  // |m| within gate_fraction of the reference strength, plus slack_uT; true without a reference
  bool strength_passes(double strength_uT, double reference_uT, double gate_fraction,
                       double slack_uT) const {
    return !(has_strength_ &&
             std::abs(strength_uT - reference_uT) > gate_fraction * reference_uT + slack_uT);
  }

  bool has_dip_reference() const { return has_dip_; }
  void offer_dip_reference(const Eigen::Vector3d& accel_reading_mps2, const Eigen::Vector3d& mag_reading_uT) {
    if (has_dip_) return;
    dip_accel_reading_mps2_ = accel_reading_mps2;
    dip_mag_reading_uT_ = mag_reading_uT;
    has_dip_ = true;
  }
  // the dip reference belongs to an attitude: it goes when the attitude is dropped
  void forget_dip_reference() { has_dip_ = false; }
  // the angle between gravity and the field within gate_rad + slack_rad of the reference's;
  // true without a reference
  bool dip_passes(const RefParams& r, const Eigen::Vector3d& accel_reading_mps2,
                  const Eigen::Vector3d& mag_reading_uT, double gate_rad, double slack_rad) const {
    return !(has_dip_ && std::abs(dip_angle_rad(r, accel_reading_mps2, mag_reading_uT) -
                                  dip_angle_rad(r, dip_accel_reading_mps2_, dip_mag_reading_uT_)) >
                             gate_rad + slack_rad);
  }
  // the angle between the corrected specific force and the corrected field
  static double dip_angle_rad(const RefParams& r, const Eigen::Vector3d& accel_reading_mps2,
                              const Eigen::Vector3d& mag_reading_uT) {
    const Eigen::Vector3d u_gravity = ReferenceErrorModel::specific_force(r, accel_reading_mps2).normalized();
    const Eigen::Vector3d u_mag = ReferenceErrorModel::field(r, mag_reading_uT).normalized();
    return std::acos(std::clamp(u_gravity.dot(u_mag), -1.0, 1.0));
  }

 private:
  Eigen::Vector3d strength_reading_uT_ = Eigen::Vector3d::Zero();
  bool has_strength_ = false;
  Eigen::Vector3d dip_accel_reading_mps2_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d dip_mag_reading_uT_ = Eigen::Vector3d::Zero();
  bool has_dip_ = false;
};

}  // namespace imucal::filter
