#include "motion_timeline.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include "math/so3.hpp"
#include "core/units.hpp"

namespace imucal::sim::detail {

namespace {

struct Taper {
  double value = 1.0;
  double derivative_per_s = 0.0;
};

// Quintic "smootherstep" ramp up over [0, ramp], 1 in the middle, ramp down at the end: value,
// slope and curvature are continuous, so the angular acceleration is smooth (no jerk steps).
Taper taper(double tau_s, double length_s, double ramp_s) {
  const auto ramp = [ramp_s](double x_s) {
    const double x = x_s / ramp_s;
    return Taper{x * x * x * (10.0 + x * (-15.0 + 6.0 * x)),
                 30.0 * x * x * (1.0 - x) * (1.0 - x) / ramp_s};
  };
  if (tau_s < ramp_s) return ramp(tau_s);
  if (length_s - tau_s < ramp_s) {
    const Taper down = ramp(length_s - tau_s);
    return {down.value, -down.derivative_per_s};
  }
  return {};
}

}  // namespace

BodyMotion segment_motion(const MotionSegment& segment, double t_s) {
  BodyMotion motion;
  motion.omega_body_radps = segment.rate_radps;
  if (!segment.smooth()) return motion;
  const double tau_s = t_s - segment.start_s;
  const Taper w = taper(tau_s, segment.end_s - segment.start_s, segment.ramp_s);
  for (int axis = 0; axis < 3; ++axis) {
    double wave = 0.0;
    double wave_rate = 0.0;
    for (const Sinusoid& s : segment.waves[axis]) {
      const double arg = s.angular_frequency_radps * tau_s + s.phase_rad;
      wave += s.amplitude_radps * std::sin(arg);
      wave_rate += s.amplitude_radps * s.angular_frequency_radps * std::cos(arg);
    }
    motion.omega_body_radps[axis] += w.value * wave;
    motion.alpha_body_radps2[axis] = w.derivative_per_s * wave + w.value * wave_rate;
  }
  return motion;
}

MotionTimeline::MotionTimeline(std::vector<MotionSegment> segments)
    : segments_(std::move(segments)) {
  // Empty pieces (e.g. zero-length paper pauses) would break the left-continuous lookup.
  std::erase_if(segments_, [](const MotionSegment& s) { return !(s.end_s > s.start_s); });
  assert(segments_.empty() || segments_.front().start_s == 0.0);
  for (std::size_t i = 1; i < segments_.size(); ++i) {
    assert(segments_[i].start_s == segments_[i - 1].end_s);
  }
}

BodyMotion MotionTimeline::motion_at(double t_s) const {
  if (t_s <= 0.0 || t_s > end_s()) return {};
  // First segment whose end is >= t: the one with start < t <= end.
  const auto it = std::lower_bound(segments_.begin(), segments_.end(), t_s,
                                   [](const MotionSegment& s, double t) { return s.end_s < t; });
  return segment_motion(*it, t_s);
}

Eigen::Matrix3d MotionTimeline::rotation_between(double t0_s, double t1_s) const {
  Eigen::Matrix3d delta = Eigen::Matrix3d::Identity();
  double t_s = std::max(t0_s, 0.0);
  const double stop_s = std::min(t1_s, end_s());
  // First segment whose end is > t: the one with start <= t < end.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t_s,
                             [](double t, const MotionSegment& s) { return t < s.end_s; });
  for (; t_s < stop_s && it != segments_.end(); ++it) {
    const double piece_end_s = std::min(stop_s, it->end_s);
    const double length_s = piece_end_s - t_s;
    if (!it->smooth()) {
      if (!it->rate_radps.isZero(0.0)) delta = delta * so3::exp(it->rate_radps * length_s);
    } else {
      // 4th-order Magnus with two Gauss points for dR/dt = R [omega]x:
      // phi = h/2 (w1 + w2) + sqrt(3)/12 h^2 (w1 x w2).
      const auto steps = static_cast<int>(std::ceil(length_s / kMaxSubstep_s - 1e-9));
      const int n = std::max(steps, 1);
      const double h = length_s / n;
      const double c1 = 0.5 - std::sqrt(3.0) / 6.0;
      const double c2 = 0.5 + std::sqrt(3.0) / 6.0;
      for (int i = 0; i < n; ++i) {
        const double a_s = t_s + i * h;
        const Eigen::Vector3d w1 = segment_motion(*it, a_s + c1 * h).omega_body_radps;
        const Eigen::Vector3d w2 = segment_motion(*it, a_s + c2 * h).omega_body_radps;
        const Eigen::Vector3d phi =
            0.5 * h * (w1 + w2) + (std::sqrt(3.0) / 12.0) * h * h * w1.cross(w2);
        delta = delta * so3::exp(phi);
      }
    }
    t_s = piece_end_s;
  }
  return delta;
}

}  // namespace imucal::sim::detail
