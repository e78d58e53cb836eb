// The distinct static poses seen so far: gravity directions (body frame, unit) at least
// kSeparation_rad apart from each other. Multi-position calibration of an accelerometer needs
// as many of them as it has parameters (docs/robust_filter.md §4.3). Fixed capacity: beyond
// it, further poses are not counted (more than the capacity is never needed).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>

namespace imucal::filter {

class StaticPoseSet {
 public:
  static constexpr double kSeparation_rad = 0.5235987755982988;  // 30°
  static constexpr std::size_t kCapacity = 26;  // more than enough: 30° cells cover the sphere

  // Counts a new pose when `up` (unit) is at least kSeparation_rad from every one seen.
  void observe(const Eigen::Vector3d& up) {
    const double min_cos = std::cos(kSeparation_rad);
    for (std::size_t i = 0; i < stored_; ++i)
      if (poses_[i].dot(up) > min_cos) return;
    if (stored_ < kCapacity) poses_[stored_++] = up;
  }
  std::size_t count() const { return stored_; }
  void clear() { stored_ = 0; }

 private:
  std::array<Eigen::Vector3d, kCapacity> poses_{};
  std::size_t stored_ = 0;
};

}  // namespace imucal::filter
