#include "scenario_motion.hpp"

#include <algorithm>
#include <vector>

#include "sim/sim_config.hpp"
#include "core/units.hpp"

namespace imucal::sim::detail {

namespace {

constexpr double kBreakMin_s = 3.0;
constexpr double kBreakMax_s = 6.0;
constexpr double kMotionMin_s = 10.0;
constexpr double kMotionMax_s = 20.0;
constexpr double kRampLength_s = 1.5;
constexpr double kPeakMin_radps = 2.0;
constexpr double kPeakMax_radps = 4.0;
constexpr double kWaveMin_hz = 0.05;
constexpr double kWaveMax_hz = 0.4;
constexpr double kPeakGrid_s = 0.02;

MotionSegment rest(double start_s, double end_s) {
  MotionSegment s;
  s.start_s = start_s;
  s.end_s = end_s;
  return s;
}

MotionSegment random_motion(double start_s, double end_s, SimRng& rng) {
  MotionSegment s = rest(start_s, end_s);
  s.ramp_s = kRampLength_s;
  for (auto& axis_waves : s.waves) {
    // A per-axis weight keeps every axis excited while the axes still differ.
    const double axis_weight = rng.uniform(0.6, 1.0);
    for (Sinusoid& wave : axis_waves) {
      wave.amplitude_radps = axis_weight * rng.uniform(0.3, 1.0);
      wave.angular_frequency_radps = 2.0 * units::kPi * rng.uniform(kWaveMin_hz, kWaveMax_hz);
      wave.phase_rad = rng.uniform(0.0, 2.0 * units::kPi);
    }
  }
  const double peak_radps = rng.uniform(kPeakMin_radps, kPeakMax_radps);
  // Scale the waves so that the largest |omega| over the segment equals the drawn peak.
  double max_radps = 0.0;
  for (double t_s = start_s; t_s <= end_s; t_s += kPeakGrid_s) {
    max_radps = std::max(max_radps, segment_motion(s, t_s).omega_body_radps.norm());
  }
  if (max_radps > 0.0) {
    for (auto& axis_waves : s.waves) {
      for (Sinusoid& wave : axis_waves) wave.amplitude_radps *= peak_radps / max_radps;
    }
  }
  return s;
}

}  // namespace

MotionTimeline build_paper_motion(double duration_s, double rate_radps, const std::array<bool, 3>& axes) {
  constexpr int kPauses = kPaperRotations + 1;
  const double pause_s = (duration_s - kPaperRotations * kPaperRotation_s) / kPauses;
  std::vector<MotionSegment> segments;
  double t_s = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < 6; ++i) {
      segments.push_back(rest(t_s, t_s + pause_s));
      t_s += pause_s;
      MotionSegment turn = rest(t_s, t_s + kPaperRotation_s);
      if (axes[static_cast<std::size_t>(axis)]) turn.rate_radps[axis] = (i % 2 == 0) ? rate_radps : -rate_radps;
      segments.push_back(turn);
      t_s += kPaperRotation_s;
    }
  }
  segments.push_back(rest(t_s, duration_s));
  return MotionTimeline(std::move(segments));
}

MotionTimeline build_tumble_motion(double duration_s, SimRng& rng) {
  std::vector<MotionSegment> segments;
  double t_s = 0.0;
  for (;;) {
    const double break_s = rng.uniform(kBreakMin_s, kBreakMax_s);
    const double motion_s = rng.uniform(kMotionMin_s, kMotionMax_s);
    if (t_s + break_s + motion_s + kBreakMin_s > duration_s) break;
    const double motion_start_s = t_s + break_s;
    const double motion_end_s = motion_start_s + motion_s;
    segments.push_back(rest(t_s, motion_start_s));
    segments.push_back(random_motion(motion_start_s, motion_end_s, rng));
    t_s = motion_end_s;
  }
  segments.push_back(rest(t_s, duration_s));
  return MotionTimeline(std::move(segments));
}

MotionTimeline build_static_motion(double duration_s) {
  return MotionTimeline({rest(0.0, duration_s)});
}

}  // namespace imucal::sim::detail
