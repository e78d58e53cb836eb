#include "reference/axis_angle_reference.hpp"

#include <cmath>

#include "core/units.hpp"

namespace imucal::reference {

Eigen::Vector3d AxisAngleReference::angles(const Eigen::Vector3d& a, const Eigen::Vector3d& m) {
  return {std::atan2(a.y(), a.z()), std::atan2(-a.x(), a.z()), std::atan2(-m.y(), m.x())};
}

std::optional<Eigen::Vector3d> AxisAngleReference::update(double time_s,
                                                          const Eigen::Vector3d& accel_mps2,
                                                          const Eigen::Vector3d& mag_uT) {
  Eigen::Vector3d now = angles(accel_mps2, mag_uT);
  if (!has_previous_) {
    has_previous_ = true;
    previous_time_s_ = time_s;
    previous_angles_ = now;
    return std::nullopt;
  }
  // unwrap: choose the branch nearest the previous angle
  constexpr double kTwoPi = 2.0 * units::kPi;
  for (int i = 0; i < 3; ++i)
    now[i] += kTwoPi * std::round((previous_angles_[i] - now[i]) / kTwoPi);
  const double dt_s = time_s - previous_time_s_;
  if (!(dt_s > 0.0)) return std::nullopt;
  const Eigen::Vector3d rate_radps = (now - previous_angles_) / dt_s;  // eq. 22
  previous_angles_ = now;
  previous_time_s_ = time_s;
  return rate_radps;
}

}  // namespace imucal::reference
