// The observations an attitude track's iterated update takes (docs/robust_filter.md §3.3,
// §4.1): direction fixes of gravity or the field, and norm fixes of their magnitudes, each a
// raw reading corrected by the reference errors r of the current iterate. Pure functions of
// ReferenceErrorModel; no state.
#pragma once

#include <Eigen/Core>
#include <algorithm>

#include "filter/attitude_track.hpp"
#include "filter/reference_error_model.hpp"

namespace imucal::filter {

enum class ReferenceSensor { accel, mag };

// Keeps a measurement source's noise scale λ ≥ 1 matched to its innovations:
// λ follows the mean of NIS/dof (each sample's contribution capped, so outliers pull little).
struct AdaptiveNoiseScale {
  double lambda = 1.0;
  void observe(double nis, double dof, double gate) {
    const double ratio = std::min(nis, gate) / dof;
    lambda = std::clamp(lambda * (1.0 + kRate * (ratio - 1.0)), 1.0, 1e4);
  }
  static constexpr double kRate = 0.05;
};

// A direction observation (eq. 3.3–3.5): a reading of `sensor` in the body at the stretch's
// end, turned by `rotation` (the field's age), compared with its navigation-frame reference.
// Its noise is variance·λ of `scale`, which the update also teaches.
struct DirectionFix {
  Eigen::Vector3d reading;
  const NavDirection* reference;
  ReferenceSensor sensor;
  double variance;  // rad², per axis
  AdaptiveNoiseScale* scale;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

// A norm observation (eq. 4.4, 4.5): |corrected reading| − |corrected anchor| (mag) or
// |specific force| (accel, anchor null) equals `target`.
struct NormFix {
  Eigen::Vector3d reading;
  const NavDirection* anchor;
  ReferenceSensor sensor;
  double target;
  double variance;  // of the norm, in the sensor's unit squared
};

// the reading corrected by r (eq. 4.1, 4.2), and its Jacobian ∂x/∂r where asked for
inline Eigen::Vector3d corrected_reading(ReferenceSensor sensor, const ReferenceErrorModel::Params& r,
                                         const Eigen::Vector3d& reading,
                                         ReferenceErrorModel::Jacobian* jacobian) {
  using RefModel = ReferenceErrorModel;
  if (sensor == ReferenceSensor::accel) {
    if (jacobian) *jacobian = RefModel::specific_force_jacobian(r, reading);
    return RefModel::specific_force(r, reading);
  }
  if (jacobian) *jacobian = RefModel::field_jacobian();
  return RefModel::field(r, reading);
}

// eq. 3.4: the reference's navigation-frame direction v(r) = R_anchor · x(r)/|x(r)|, and ∂v/∂r
inline Eigen::Vector3d reference_direction(const NavDirection& reference, ReferenceSensor sensor,
                                           const ReferenceErrorModel::Params& r,
                                           ReferenceErrorModel::Jacobian* jacobian) {
  ReferenceErrorModel::Jacobian dx;
  const Eigen::Vector3d x = corrected_reading(sensor, r, reference.reading, jacobian ? &dx : nullptr);
  if (jacobian) *jacobian = reference.R_nav_from_anchor * ReferenceErrorModel::direction_jacobian(x, dx);
  return reference.R_nav_from_anchor * x.normalized();
}

}  // namespace imucal::filter
