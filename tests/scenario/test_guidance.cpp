// The guidance against the simulator (docs/guidance.md): the needs name the motion a capture
// lacked, and go once that motion is made.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "scenario_runner.hpp"

using namespace imucal;
using imucal::test_support::random_truth;
using imucal::test_support::run_scenario;

namespace {

bool has_need(const filter::Calibration& c, const std::string& code) {
  return std::any_of(c.needs.begin(), c.needs.end(), [&](const filter::Need& n) { return n.code == code; });
}

std::string codes(const filter::Calibration& c) {
  std::string out;
  for (const auto& n : c.needs) out += n.code + " ";
  return out;
}

}  // namespace

// GIVEN the paper's experiment with the turns about z left out, WHEN calibrated by the default
// method, THEN z is not observable, the calibration is not converged, and its needs name z
// alone of the rotations.
TEST(guidance_scenarios, a_capture_turned_about_x_and_y_only_asks_for_z) {
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    auto config = random_truth(sim::Scenario::paper, seed);
    config.paper_axes = {true, true, false};
    const auto r = run_scenario(config, filter::FilterOptions{});
    const auto& c = r.calibration;
    EXPECT_FALSE(c.observable[2]) << "seed " << seed;
    EXPECT_FALSE(c.converged) << "seed " << seed;
    EXPECT_TRUE(has_need(c, "rotate_z")) << "seed " << seed << ": " << codes(c);
    EXPECT_FALSE(has_need(c, "rotate_x")) << "seed " << seed << ": " << codes(c);
    EXPECT_FALSE(has_need(c, "rotate_y")) << "seed " << seed << ": " << codes(c);
    // z's only "rotation" is the noise of the moving blocks' means: E|mean| = σ·√(2/(π·n)),
    // 1.3e-3 rad/s for 10 ticks of 0.005 rad/s, over 120 s of turning: 0.15 rad, far below
    // the 90° the need asks for
    EXPECT_LT(c.coverage.rotation_rad[2], 0.3) << "seed " << seed;
    EXPECT_GT(c.coverage.rotation_rad[0], 10.0) << "seed " << seed;  // 6 turns of 5 rad
  }
}

// GIVEN the same experiment with the turns about z, THEN z becomes observable, the need goes,
// and the calibration converges with nothing left to do.
TEST(guidance_scenarios, once_z_is_turned_its_need_goes) {
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    const auto r = run_scenario(random_truth(sim::Scenario::paper, seed), filter::FilterOptions{});
    const auto& c = r.calibration;
    EXPECT_TRUE(c.observable[2]) << "seed " << seed;
    EXPECT_FALSE(has_need(c, "rotate_z")) << "seed " << seed << ": " << codes(c);
    EXPECT_TRUE(c.converged) << "seed " << seed << ": " << codes(c);
    EXPECT_TRUE(c.needs.empty()) << "seed " << seed;
    EXPECT_GT(c.coverage.rotation_rad[2], 10.0) << "seed " << seed;
    for (const auto& kind : c.progress.value)
      for (double p : kind) EXPECT_GE(p, 0.0);
  }
}

// GIVEN a capture at rest throughout, with the accelerometer's offsets estimated (the default),
// THEN the needs name every rotation and the faces, and the pose count is one.
TEST(guidance_scenarios, a_static_capture_asks_for_every_rotation_and_the_faces) {
  const auto r = run_scenario(random_truth(sim::Scenario::stationary, 1), filter::FilterOptions{});
  const auto& c = r.calibration;
  EXPECT_FALSE(c.converged);
  for (const char* code : {"rotate_x", "rotate_y", "rotate_z", "place_face"})
    EXPECT_TRUE(has_need(c, code)) << code << ": " << codes(c);
  EXPECT_EQ(c.coverage.static_poses, 1u);
  EXPECT_LT(c.coverage.rotation_rad.maxCoeff(), 0.05);  // a few blocks taken for motion
  // AND without the accelerometer's errors estimated, the faces are not asked for
  filter::FilterOptions gyro_only;
  gyro_only.accel_model = filter::AccelModel::none;
  const auto g = run_scenario(random_truth(sim::Scenario::stationary, 1), gyro_only);
  EXPECT_FALSE(has_need(g.calibration, "place_face")) << codes(g.calibration);
  EXPECT_TRUE(has_need(g.calibration, "rotate_z")) << codes(g.calibration);
}

// GIVEN the paper's experiment and the paper's method, THEN the same rules hold for it. Its
// estimate settles near a scale σ of 5e-3 and an offset σ of 1e-3 rad/s on this experiment,
// above the default targets, so the targets here are set within its reach.
TEST(guidance_scenarios, the_paper_method_names_the_axis_it_was_not_turned_about) {
  filter::FilterOptions paper;
  paper.method = filter::Method::paper;
  paper.accel_model = filter::default_accel_model(filter::Method::paper);
  paper.targets.gyro_scale = 1e-2;
  paper.targets.gyro_offset_radps = 3e-3;
  auto config = random_truth(sim::Scenario::paper, 3);
  config.paper_axes = {true, false, true};
  const auto r = run_scenario(config, paper);
  EXPECT_FALSE(r.calibration.converged);
  EXPECT_TRUE(has_need(r.calibration, "rotate_y")) << codes(r.calibration);
  EXPECT_FALSE(has_need(r.calibration, "rotate_x")) << codes(r.calibration);
  EXPECT_FALSE(has_need(r.calibration, "rotate_z")) << codes(r.calibration);
  // AND with every axis turned, it converges at those targets
  const auto all = run_scenario(random_truth(sim::Scenario::paper, 3), paper);
  EXPECT_TRUE(all.calibration.converged) << codes(all.calibration);
}
