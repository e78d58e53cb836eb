// Progress, converged, needs and the time to settle (docs/guidance.md), and the coverage they
// read (coverage.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "imucal/core/error.hpp"
#include "imucal/filter/calibration.hpp"
#include "imucal/filter/coverage.hpp"
#include "filter/guidance.hpp"

using namespace imucal::filter;

namespace {

std::size_t at(ParameterKind kind) { return static_cast<std::size_t>(kind); }

SettleInputs robust_inputs(std::size_t poses_needed = 6) {
  SettleInputs in;
  in.prior_sigma[at(ParameterKind::gyro_scale)] = 0.1;
  in.prior_sigma[at(ParameterKind::gyro_misalignment)] = 0.02;
  in.prior_sigma[at(ParameterKind::gyro_offset)] = 0.1;
  in.prior_sigma[at(ParameterKind::accel_offset)] = 0.5;
  in.prior_sigma[at(ParameterKind::accel_scale)] = 0.03;
  in.prior_sigma[at(ParameterKind::hard_iron)] = 60.0;
  in.observable_fraction = 0.25;
  in.accel_poses_needed = poses_needed;
  return in;
}

// A gyro-only calibration with every axis settled below the default targets.
Calibration settled_gyro() {
  Calibration c;
  c.model = GyroModel::scale_bias;
  c.scale_sigma.setConstant(1e-3);
  c.bias_sigma_radps.setConstant(5e-5);
  c.observable = {true, true, true};
  return c;
}

bool has_need(const Calibration& c, const std::string& code) {
  return std::any_of(c.needs.begin(), c.needs.end(), [&](const Need& n) { return n.code == code; });
}

}  // namespace

TEST(guidance, progress_runs_from_the_prior_to_the_target_on_a_log_scale) {
  EXPECT_EQ(settle_progress(0.1, 0.1, 1e-3), 0.0);
  EXPECT_EQ(settle_progress(1e-3, 0.1, 1e-3), 1.0);
  EXPECT_EQ(settle_progress(1e-4, 0.1, 1e-3), 1.0);
  // the geometric mean of prior and target is half way (eq. G.1)
  EXPECT_NEAR(settle_progress(1e-2, 0.1, 1e-3), 0.5, 1e-12);
  // above the prior: nothing yet
  EXPECT_EQ(settle_progress(0.2, 0.1, 1e-3), 0.0);
}

TEST(guidance, converged_only_when_every_estimated_parameter_has_settled) {
  // GIVEN every gyro parameter settled
  Calibration c = settled_gyro();
  assess(c, SettleTargets{}, robust_inputs(), nullptr);
  EXPECT_TRUE(c.converged);
  EXPECT_TRUE(c.needs.empty());
  EXPECT_FALSE(c.eta_s.has_value());
  // WHEN z is not observable, though x and y are settled
  c.scale_sigma[2] = 0.11;
  c.observable = {true, true, false};
  assess(c, SettleTargets{}, robust_inputs(), nullptr);
  // THEN not converged, and the need names z only
  EXPECT_FALSE(c.converged);
  EXPECT_TRUE(has_need(c, "rotate_z"));
  EXPECT_FALSE(has_need(c, "rotate_x"));
  EXPECT_FALSE(has_need(c, "rotate_y"));
  EXPECT_EQ(c.progress.value[at(ParameterKind::gyro_scale)][2], 0.0);
  EXPECT_EQ(c.progress.value[at(ParameterKind::gyro_scale)][0], 1.0);
}

TEST(guidance, an_offset_above_its_target_asks_to_hold_still) {
  Calibration c = settled_gyro();
  c.bias_sigma_radps[1] = 3e-4;
  assess(c, SettleTargets{}, robust_inputs(), nullptr);
  EXPECT_FALSE(c.converged);
  ASSERT_EQ(c.needs.size(), 1u);
  EXPECT_EQ(c.needs[0].code, "hold_still");
  // AND a configured target of 5e-4 rad/s accepts it
  SettleTargets loose;
  loose.gyro_offset_radps = 5e-4;
  assess(c, loose, robust_inputs(), nullptr);
  EXPECT_TRUE(c.converged);
}

TEST(guidance, an_accelerometer_short_of_poses_asks_for_another_face) {
  Calibration c = settled_gyro();
  c.accel_model = AccelModel::bias;
  c.accel.bias_sigma_mps2.setConstant(0.2);
  c.coverage.static_poses = 3;
  assess(c, SettleTargets{}, robust_inputs(6), nullptr);
  EXPECT_FALSE(c.converged);
  ASSERT_TRUE(has_need(c, "place_face"));
  const auto need = std::find_if(c.needs.begin(), c.needs.end(), [](const Need& n) { return n.code == "place_face"; });
  EXPECT_NE(need->text.find("3 of 6 poses"), std::string::npos) << need->text;
  // AND once the poses are there, it asks to rest on them instead
  c.coverage.static_poses = 6;
  assess(c, SettleTargets{}, robust_inputs(6), nullptr);
  EXPECT_FALSE(has_need(c, "place_face"));
  EXPECT_TRUE(has_need(c, "hold_still"));
}

TEST(guidance, the_misalignment_of_a_column_asks_for_rotation_about_that_axis) {
  Calibration c = settled_gyro();
  c.model = GyroModel::full;
  c.matrix_sigma.setConstant(1e-3);
  c.matrix_sigma(0, 1) = 5e-3;  // H(x, y): taught by rotation about y
  assess(c, SettleTargets{}, robust_inputs(), nullptr);
  EXPECT_FALSE(c.converged);
  EXPECT_TRUE(has_need(c, "rotate_y"));
  EXPECT_FALSE(has_need(c, "rotate_x"));
}

TEST(guidance, a_disturbed_field_and_a_long_time_without_rest_come_first) {
  Calibration c = settled_gyro();
  c.scale_sigma[0] = 0.05;
  c.observable[0] = false;
  c.coverage.field_disturbed = true;
  c.coverage.since_rest_s = 34.0;
  assess(c, SettleTargets{}, robust_inputs(), nullptr);
  ASSERT_GE(c.needs.size(), 3u);
  EXPECT_EQ(c.needs[0].code, "magnetic_disturbance");
  EXPECT_EQ(c.needs[1].code, "hold_still");
  EXPECT_NE(c.needs[1].text.find("34 s"), std::string::npos);
  EXPECT_EQ(c.needs[2].code, "rotate_x");
}

TEST(guidance, the_time_to_settle_extrapolates_the_growth_of_information) {
  // GIVEN a scale σ with information growing at k per second: σ² = 1/(1/σ0² + k·t)
  const double k = 1e4;  // 1/σ² per second
  SettleClock clock;
  const auto calibration_at = [&](double t_s) {
    Calibration c = settled_gyro();
    c.scale_sigma[2] = 1.0 / std::sqrt(100.0 + k * t_s);
    c.observable = {true, true, true};
    c.time_s = t_s;
    return c;
  };
  for (double t = 0.0; t <= 20.0; t += SettleClock::kSample_s) {
    const Calibration c = calibration_at(t);
    if (clock.wants_sample(t)) clock.record(t, parameter_sigmas(c, robust_inputs()));
  }
  // WHEN the calibration at 20 s is assessed (σ = 2.2e-3, above the target of 2e-3)
  Calibration c = calibration_at(20.0);
  assess(c, SettleTargets{}, robust_inputs(), &clock);
  // THEN the time is (1/target² − I_now)/k (eq. G.2)
  ASSERT_TRUE(c.eta_s.has_value());
  const double expected_s = (1.0 / (2e-3 * 2e-3) - (100.0 + k * 20.0)) / k;
  EXPECT_NEAR(*c.eta_s, expected_s, 1e-6 * expected_s);
}

TEST(guidance, no_time_to_settle_without_a_gain) {
  SettleClock clock;
  Calibration c = settled_gyro();
  c.scale_sigma[2] = 0.05;
  c.observable[2] = false;
  for (double t = 0.0; t <= 20.0; t += SettleClock::kSample_s) {
    c.time_s = t;
    clock.record(t, parameter_sigmas(c, robust_inputs()));
  }
  assess(c, SettleTargets{}, robust_inputs(), &clock);
  EXPECT_FALSE(c.eta_s.has_value());
  EXPECT_FALSE(c.needs.empty());
}

TEST(guidance, the_calibration_object_carries_it_all_and_reads_it_back) {
  Calibration c = settled_gyro();
  c.scale_sigma[2] = 0.05;
  c.observable[2] = false;
  c.coverage.rotation_rad = Eigen::Vector3d(3.0, 2.5, 0.1);
  c.coverage.static_poses = 2;
  assess(c, SettleTargets{}, robust_inputs(), nullptr);
  c.eta_s = 42.0;
  const nlohmann::json j = to_json(c);
  EXPECT_EQ(j["needs"][0]["code"], "rotate_z");
  EXPECT_EQ(j["coverage"]["static_poses"], 2);
  EXPECT_FALSE(j["coverage"].contains("field_sphere"));  // the field's errors are not estimated
  EXPECT_TRUE(j["progress"].contains("gyro_offset"));
  EXPECT_FALSE(j["progress"].contains("accel_offset"));
  const Calibration back = calibration_from_json(j);
  EXPECT_EQ(back.needs, c.needs);
  EXPECT_EQ(back.progress.value, c.progress.value);
  EXPECT_EQ(back.coverage.rotation_rad, c.coverage.rotation_rad);
  EXPECT_EQ(back.eta_s, c.eta_s);
  // AND a malformed need is refused by name
  nlohmann::json bad = j;
  bad["needs"][0]["text"] = 3;
  EXPECT_THROW(calibration_from_json(bad), imucal::InputError);
}

TEST(coverage, rotation_counts_only_once_a_fix_ends_it) {
  CoverageTracker t;
  t.start(0.0);
  t.add_motion(Eigen::Vector3d(1.0, -0.5, 0.0), 2.0);
  EXPECT_EQ(t.report(2.0, false).rotation_rad, Eigen::Vector3d(0.0, 0.0, 0.0));
  t.fix_accepted(2.5);
  EXPECT_EQ(t.report(3.0, false).rotation_rad, Eigen::Vector3d(2.0, 1.0, 0.0));
  EXPECT_DOUBLE_EQ(t.report(3.0, false).since_rest_s, 0.5);
  // a lost stretch teaches nothing
  t.add_motion(Eigen::Vector3d(0.0, 0.0, 1.0), 3.0);
  t.stretch_lost();
  t.fix_accepted(7.0);
  EXPECT_EQ(t.report(7.0, false).rotation_rad, Eigen::Vector3d(2.0, 1.0, 0.0));
}

TEST(coverage, the_field_sphere_fills_with_directions_from_every_side) {
  SphereCells cells;
  cells.mark(Eigen::Vector3d::UnitZ());
  EXPECT_DOUBLE_EQ(cells.fraction(), 1.0 / SphereCells::kCells);
  // a fine spiral over the whole sphere enters every cell
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double z = -1.0 + (2.0 * i + 1.0) / n;
    const double longitude = 2.399963229728653 * i;  // the golden angle
    const double r = std::sqrt(1.0 - z * z);
    cells.mark(Eigen::Vector3d(r * std::cos(longitude), r * std::sin(longitude), z));
  }
  EXPECT_DOUBLE_EQ(cells.fraction(), 1.0);
  // one hemisphere is half the cells
  SphereCells upper;
  for (int i = 0; i < n; ++i) {
    const double z = (i + 0.5) / n;
    const double longitude = 2.399963229728653 * i;
    const double r = std::sqrt(1.0 - z * z);
    upper.mark(Eigen::Vector3d(r * std::cos(longitude), r * std::sin(longitude), z));
  }
  EXPECT_DOUBLE_EQ(upper.fraction(), 0.5);
  // a zero or non-finite reading marks nothing
  SphereCells none;
  none.mark(Eigen::Vector3d::Zero());
  none.mark(Eigen::Vector3d(NAN, 0.0, 0.0));
  EXPECT_EQ(none.fraction(), 0.0);
}
