// Private to the simulator: the body-rate timeline of each scenario.
#pragma once

#include <array>

#include "motion_timeline.hpp"
#include "sim_rng.hpp"

namespace imucal::sim::detail {

// 18 rotations of kPaperRotation_s at +-rate about x, then y, then z (per axis three +/- pairs),
// with equal pauses before, between and after them filling duration_s (>= 18 rotations). The
// rotations about an axis not in `axes` are rests instead, so the timeline keeps its shape.
MotionTimeline build_paper_motion(double duration_s, double rate_radps, const std::array<bool, 3>& axes);

// Static breaks of 3-6 s alternating with smooth random motion segments of 10-20 s (three
// tapered sinusoids per axis, 0.05-0.4 Hz, peak |omega| 2-4 rad/s); starts with a break and
// ends with one of at least 3 s. Draws from `rng` (the motion stream) in a fixed order.
MotionTimeline build_tumble_motion(double duration_s, SimRng& rng);

// At rest for duration_s.
MotionTimeline build_static_motion(double duration_s);

}  // namespace imucal::sim::detail
