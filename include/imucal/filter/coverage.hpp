// What motion a calibration has seen, as the guidance needs it (docs/guidance.md §3): the
// rotation about each body axis that ended at an accepted fix, the distinct static poses, and
// the share of the field sphere the corrected magnetometer has pointed through. Fixed storage;
// nothing allocates. Not thread-safe.
#pragma once

#include <Eigen/Core>
#include <bitset>
#include <cmath>
#include <cstddef>

#include "imucal/filter/static_pose_set.hpp"

namespace imucal::filter {

// The coverage a calibration object reports.
struct Coverage {
  // rad, per body axis: Σ|ω_i|·Δt over the motion between two fixes the estimate accepted
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();
  std::size_t static_poses = 0;  // gravity directions at least 30° apart
  bool field_estimated = false;  // the magnetometer's errors are estimated: field_sphere holds
  double field_sphere = 0.0;     // share of the field sphere's equal-area cells visited, 0–1
  bool field_disturbed = false;  // the latest static field fix was refused as disturbed
  double since_rest_s = 0.0;     // capture time since the last rest that gave a fix (or the start)
};

// Equal-area cells on the unit sphere: kBands bands of equal height in z (Archimedes: equal
// height, equal area), each cut into kSectors equal sectors of longitude.
class SphereCells {
 public:
  static constexpr int kBands = 8;
  static constexpr int kSectors = 16;
  static constexpr int kCells = kBands * kSectors;

  void mark(const Eigen::Vector3d& direction) {
    const double norm = direction.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) return;
    const Eigen::Vector3d u = direction / norm;
    const int band = clamp_index(static_cast<int>(std::floor((u.z() + 1.0) * 0.5 * kBands)), kBands);
    const double longitude = std::atan2(u.y(), u.x()) + kPi;  // [0, 2π]
    const int sector = clamp_index(static_cast<int>(std::floor(longitude / (2.0 * kPi) * kSectors)), kSectors);
    visited_.set(static_cast<std::size_t>(band * kSectors + sector));
  }
  double fraction() const { return static_cast<double>(visited_.count()) / kCells; }
  void clear() { visited_.reset(); }

 private:
  static constexpr double kPi = 3.14159265358979323846;
  static int clamp_index(int i, int count) { return i < 0 ? 0 : (i >= count ? count - 1 : i); }
  std::bitset<kCells> visited_;
};

class CoverageTracker {
 public:
  // A stretch of motion at a calibrated body rate (rad/s) for dt_s; counted once a fix ends it.
  void add_motion(const Eigen::Vector3d& rate_radps, double dt_s) {
    pending_rad_ += rate_radps.cwiseAbs() * dt_s;
  }
  // A fix the estimate accepted at the end of the motion since the last one.
  void fix_accepted(double time_s) {
    rotation_rad_ += pending_rad_;
    pending_rad_.setZero();
    last_fix_time_s_ = time_s;
    has_fix_ = true;
  }
  // The attitude was lost or replaced: the motion since the last fix taught nothing.
  void stretch_lost() { pending_rad_.setZero(); }
  void rest(const Eigen::Vector3d& up) { poses_.observe(up.normalized()); }
  void field(const Eigen::Vector3d& corrected_uT) { sphere_.mark(corrected_uT); }
  void field_fix(bool disturbed) { field_disturbed_ = disturbed; }
  void start(double time_s) {
    if (!has_start_) start_time_s_ = time_s;
    has_start_ = true;
  }

  Coverage report(double now_s, bool field_estimated) const {
    Coverage c;
    c.rotation_rad = rotation_rad_;
    c.static_poses = poses_.count();
    c.field_estimated = field_estimated;
    c.field_sphere = field_estimated ? sphere_.fraction() : 0.0;
    c.field_disturbed = field_disturbed_;
    c.since_rest_s = has_start_ ? now_s - (has_fix_ ? last_fix_time_s_ : start_time_s_) : 0.0;
    return c;
  }
  void clear() { *this = CoverageTracker{}; }

 private:
  Eigen::Vector3d rotation_rad_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d pending_rad_ = Eigen::Vector3d::Zero();
  StaticPoseSet poses_;
  SphereCells sphere_;
  bool field_disturbed_ = false;
  bool has_fix_ = false;
  bool has_start_ = false;
  double last_fix_time_s_ = 0.0;
  double start_time_s_ = 0.0;
};

}  // namespace imucal::filter
