// The IMU simulator (src/sim): the ground truth of every accuracy test, so its
// physics and conventions are checked here against independent computations.
// Suite names carry "sim" so that `ctest -R sim` selects them. Statistical tolerances are
// derived from the sample count: the mean of N samples of sigma has sigma/sqrt(N), a sample
// standard deviation has about sigma/sqrt(2N); tests allow 5 of those.
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/cli_args.hpp"
#include "../../tools/imucal/command.hpp"
#include "support/temp_dir.hpp"
#include "imucal/core/error.hpp"
#include "io/sample_csv_reader.hpp"
#include "math/so3.hpp"
#include "sim/imu_simulator.hpp"
#include "sim/sensor_model.hpp"
#include "sim/truth_json.hpp"
#include "core/units.hpp"

namespace imucal::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kG = units::kStandardGravity_mps2;

Eigen::Vector3d vec(const Vec3d& v) { return {v[0], v[1], v[2]}; }

SimConfig noiseless(Scenario scenario) {
  SimConfig c = kDefaultSimConfig;
  c.scenario = scenario;
  c.gyro_noise_radps = 0.0;
  c.accel_noise_mps2 = 0.0;
  c.mag_noise_uT = 0.0;
  return c;
}

// The true body rate recovered from one gyro sample: H^-1 (measured - b).
Eigen::Vector3d corrected_rate(const ImuSample& s, const SimTruth& truth,
                               const Eigen::Vector3d& bias_radps) {
  return truth.matrix.inverse() * (vec(s.gyro_radps) - bias_radps);
}

double rotation_error_rad(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return so3::log(a.transpose() * b).norm();
}

struct Moments {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d stddev = Eigen::Vector3d::Zero();
  long n = 0;
};

class MomentAccumulator {
 public:
  void add(const Eigen::Vector3d& v) {
    sum_ += v;
    sum_sq_ += v.cwiseProduct(v);
    ++n_;
  }
  Moments get() const {
    Moments m;
    m.n = n_;
    const double n = static_cast<double>(n_);
    m.mean = sum_ / n;
    m.stddev = ((sum_sq_ - n * m.mean.cwiseProduct(m.mean)) / (n - 1.0)).cwiseSqrt();
    return m;
  }

 private:
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_sq_ = Eigen::Vector3d::Zero();
  long n_ = 0;
};

using imucal::test_support::TempDir;

// ---------------------------------------------------------------------------------------------
// Configuration

TEST(sim_config, given_out_of_range_values_when_constructing_then_config_error_names_option) {
  struct Case {
    const char* option;
    void (*edit)(SimConfig&);
  };
  const Case cases[] = {
      {"--rate-hz", [](SimConfig& c) { c.rate_hz = -1.0; }},
      {"--rate-hz", [](SimConfig& c) { c.rate_hz = std::nan(""); }},
      {"--duration-s", [](SimConfig& c) { c.duration_s = 0.0; }},
      {"--duration-s", [](SimConfig& c) { c.duration_s = 100.0; }},  // paper needs 180 s
      {"--scale", [](SimConfig& c) { c.scale = {1.0, 0.0, 1.0}; }},
      {"--bias-radps", [](SimConfig& c) { c.bias_radps = {0.0, 1e3, 0.0}; }},
      {"--misalignment-rad", [](SimConfig& c) { c.misalignment_rad = -0.1; }},
      {"--gyro-noise-radps", [](SimConfig& c) { c.gyro_noise_radps = -1.0; }},
      {"--accel-noise-mps2", [](SimConfig& c) { c.accel_noise_mps2 = INFINITY; }},
      {"--mag-noise-uT", [](SimConfig& c) { c.mag_noise_uT = -0.1; }},
      {"--bias-rw-radps-per-sqrt-s", [](SimConfig& c) { c.bias_rw_radps_per_sqrt_s = -1.0; }},
      {"--field-uT", [](SimConfig& c) { c.field_uT = -5.0; }},
      {"--dip-deg", [](SimConfig& c) { c.dip_deg = 91.0; }},
      {"--mag-rate-hz", [](SimConfig& c) { c.mag_rate_hz = 400.0; }},
      {"--jitter-s", [](SimConfig& c) { c.jitter_s = 0.1; }},
      {"--disturbances", [](SimConfig& c) { c.disturbances = -1; }},
      {"--lever-arm-m", [](SimConfig& c) { c.lever_arm_m = Vec3d{0.0, 0.0, 11.0}; }},
      {"--rotation-rate-radps", [](SimConfig& c) { c.rotation_rate_radps = 0.0; }},
      {"--accel-bias-mps2", [](SimConfig& c) { c.accel_bias_mps2 = {0.0, 0.0, 60.0}; }},
      {"--accel-scale", [](SimConfig& c) { c.accel_scale = {1.0, -1.0, 1.0}; }},
      {"--hard-iron-uT", [](SimConfig& c) { c.hard_iron_uT = {2000.0, 0.0, 0.0}; }},
      {"--soft-iron", [](SimConfig& c) { c.soft_iron = 0.5; }},
      {"--random-attitude", [](SimConfig& c) { c.random_attitude = true; }},  // paper
  };
  for (const Case& k : cases) {
    SimConfig c = kDefaultSimConfig;
    k.edit(c);
    try {
      ImuSimulator sim(c);
      ADD_FAILURE() << "no ConfigError for " << k.option;
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr(k.option));
    }
  }
}

TEST(sim_config, given_defaults_when_resolved_then_scenario_defaults_apply) {
  SimConfig c = kDefaultSimConfig;
  EXPECT_EQ(resolved_duration_s(c), 400.0);
  EXPECT_EQ(resolved_lever_arm_m(c), (Vec3d{0.0, 0.0, 0.0}));
  EXPECT_EQ(resolved_mag_rate_hz(c), 200.0);
  c.scenario = Scenario::tumble;
  EXPECT_EQ(resolved_duration_s(c), 300.0);
  EXPECT_EQ(resolved_lever_arm_m(c), kTumbleLeverArm_m);
  c.scenario = Scenario::stationary;
  EXPECT_EQ(resolved_duration_s(c), kStaticDuration_s);
  EXPECT_EQ(parse_scenario("static"), Scenario::stationary);
  EXPECT_EQ(to_string(Scenario::tumble), "tumble");
  EXPECT_THROW(parse_scenario("spin"), ConfigError);
}

// ---------------------------------------------------------------------------------------------
// Determinism

TEST(sim_determinism, given_same_seed_when_run_twice_then_samples_are_bit_identical) {
  SimConfig c = kDefaultSimConfig;
  c.scenario = Scenario::tumble;
  c.duration_s = 40.0;
  c.misalignment_rad = 0.01;
  c.bias_rw_radps_per_sqrt_s = 1e-3;
  c.jitter_s = 1e-3;
  c.disturbances = 3;
  c.mag_rate_hz = 50.0;
  c.seed = 42;
  ImuSimulator a(c);
  ImuSimulator b(c);
  c.seed = 43;
  ImuSimulator other(c);
  ImuSample sa;
  ImuSample sb;
  ImuSample so;
  long differing = 0;
  while (a.next(sa)) {
    ASSERT_TRUE(b.next(sb));
    ASSERT_TRUE(other.next(so));
    ASSERT_EQ(sa.time_ns, sb.time_ns);
    ASSERT_EQ(sa.present, sb.present);
    ASSERT_EQ(sa.gyro_radps, sb.gyro_radps);
    ASSERT_EQ(sa.accel_mps2, sb.accel_mps2);
    ASSERT_EQ(sa.mag_uT, sb.mag_uT);
    if (so.gyro_radps != sa.gyro_radps) ++differing;
  }
  EXPECT_FALSE(b.next(sb));
  EXPECT_EQ(a.truth().matrix, b.truth().matrix);
  EXPECT_EQ(a.truth().bias_radps, b.truth().bias_radps);
  EXPECT_GT(differing, a.samples() * 9 / 10);
}

TEST(sim_determinism, given_one_noise_level_changed_then_other_sensors_are_unchanged) {
  SimConfig c = kDefaultSimConfig;
  c.scenario = Scenario::stationary;
  c.duration_s = 5.0;
  ImuSimulator a(c);
  c.gyro_noise_radps = 0.05;
  ImuSimulator b(c);
  ImuSample sa;
  ImuSample sb;
  while (a.next(sa) && b.next(sb)) {
    ASSERT_EQ(sa.accel_mps2, sb.accel_mps2);
    ASSERT_EQ(sa.mag_uT, sb.mag_uT);
    // The same realisation, scaled: n_b = 10 n_a.
    for (int i = 0; i < 3; ++i) ASSERT_NEAR(sb.gyro_radps[i], 10.0 * sa.gyro_radps[i], 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// At rest

TEST(sim_static, given_level_device_at_rest_when_noiseless_then_accel_is_plus_g_and_mag_the_field) {
  SimConfig c = noiseless(Scenario::stationary);
  c.duration_s = 2.0;
  c.field_uT = 48.0;
  c.dip_deg = 65.0;
  c.bias_radps = {0.01, -0.02, 0.03};
  ImuSimulator sim(c);
  ImuSample s;
  const double dip = units::deg_to_rad(65.0);
  while (sim.next(s)) {
    ASSERT_TRUE(s.has_gyro() && s.has_accel() && s.has_mag());
    EXPECT_NEAR(s.accel_mps2[0], 0.0, 1e-12);
    EXPECT_NEAR(s.accel_mps2[1], 0.0, 1e-12);
    EXPECT_NEAR(s.accel_mps2[2], kG, 1e-12);
    EXPECT_NEAR(s.mag_uT[0], 48.0 * std::cos(dip), 1e-12);
    EXPECT_NEAR(s.mag_uT[1], 0.0, 1e-12);
    EXPECT_NEAR(s.mag_uT[2], -48.0 * std::sin(dip), 1e-12);
    EXPECT_NEAR(s.gyro_radps[0], 0.01, 1e-15);
    EXPECT_NEAR(s.gyro_radps[1], -0.02, 1e-15);
    EXPECT_NEAR(s.gyro_radps[2], 0.03, 1e-15);
  }
  EXPECT_EQ(sim.samples(), 400);
}

TEST(sim_static, given_random_attitude_then_gravity_and_field_keep_norms_and_dip) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SimConfig c = noiseless(Scenario::stationary);
    c.duration_s = 0.1;
    c.random_attitude = true;
    c.seed = seed;
    ImuSimulator sim(c);
    ImuSample s;
    ASSERT_TRUE(sim.next(s));
    const Eigen::Vector3d f = vec(s.accel_mps2);
    const Eigen::Vector3d m = vec(s.mag_uT);
    EXPECT_NEAR(f.norm(), kG, 1e-12);
    EXPECT_NEAR(m.norm(), 50.0, 1e-12);
    // f points up, m points 60 deg below the horizon: angle between them 150 deg.
    EXPECT_NEAR(std::acos(f.normalized().dot(m.normalized())), units::deg_to_rad(150.0), 1e-9);
    EXPECT_LT((f - sim.attitude().transpose() * Eigen::Vector3d(0, 0, kG)).norm(), 1e-12);
    EXPECT_GT(rotation_error_rad(sim.attitude(), Eigen::Matrix3d::Identity()), 1e-3);
  }
}

TEST(sim_noise, given_configured_sigmas_when_at_rest_then_measured_sigmas_match) {
  SimConfig c = kDefaultSimConfig;
  c.scenario = Scenario::stationary;
  c.duration_s = 200.0;  // 40000 samples
  c.gyro_noise_radps = 0.005;
  c.accel_noise_mps2 = 0.02;
  c.mag_noise_uT = 0.2;
  c.bias_radps = {0.02, -0.03, 0.015};
  ImuSimulator sim(c);
  MomentAccumulator gyro;
  MomentAccumulator accel;
  MomentAccumulator mag;
  ImuSample s;
  while (sim.next(s)) {
    gyro.add(vec(s.gyro_radps));
    accel.add(vec(s.accel_mps2));
    mag.add(vec(s.mag_uT));
  }
  const Eigen::Vector3d field = earth_field_nav_uT(50.0, 60.0);
  const struct {
    Moments m;
    double sigma;
    Eigen::Vector3d expected_mean;
  } sensors[] = {{gyro.get(), 0.005, vec(c.bias_radps)},
                 {accel.get(), 0.02, Eigen::Vector3d(0, 0, kG)},
                 {mag.get(), 0.2, field}};
  for (const auto& sensor : sensors) {
    const double n = static_cast<double>(sensor.m.n);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(sensor.m.stddev[i], sensor.sigma, 5.0 * sensor.sigma / std::sqrt(2.0 * n));
      EXPECT_NEAR(sensor.m.mean[i], sensor.expected_mean[i], 5.0 * sensor.sigma / std::sqrt(n));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Attitude truth

// Integrates the error-corrected gyro and compares with the simulator's attitude at every
// sample. With `from_timestamps`, dt comes from the written time_ns (rounded to 1 ns).
double max_attitude_error(const SimConfig& c, bool from_timestamps) {
  ImuSimulator sim(c);
  const SimTruth truth = sim.truth();
  Eigen::Matrix3d R = sim.attitude();
  std::int64_t previous_ns = 0;
  double worst = 0.0;
  ImuSample s;
  while (sim.next(s)) {
    const double dt_s =
        from_timestamps ? units::ns_to_s(s.time_ns - previous_ns) : sim.state().interval_s;
    previous_ns = s.time_ns;
    R = R * so3::exp(corrected_rate(s, truth, sim.state().bias_radps) * dt_s);
    worst = std::max(worst, rotation_error_rad(R, sim.attitude()));
  }
  return worst;
}

TEST(sim_attitude, given_no_noise_when_gyro_is_integrated_then_truth_attitude_is_reproduced) {
  for (Scenario scenario : {Scenario::paper, Scenario::tumble}) {
    SimConfig c = noiseless(scenario);
    c.scale = {1.05, 0.95, 1.10};
    c.bias_radps = {0.02, -0.03, 0.015};
    c.misalignment_rad = 0.01;
    c.bias_rw_radps_per_sqrt_s = 1e-3;
    c.jitter_s = 1e-3;
    SCOPED_TRACE(std::string(to_string(scenario)));
    // Rounding only: R_k = R_{k-1} Exp(w_k dt) is the simulator's own definition.
    EXPECT_LT(max_attitude_error(c, false), 1e-11);
    // Timestamps are rounded to 1 ns: at most ~4 rad/s * 1 ns per step, and the errors cancel
    // (each rounding error enters two consecutive intervals with opposite signs).
    EXPECT_LT(max_attitude_error(c, true), 1e-7);
  }
}

TEST(sim_attitude, given_smooth_motion_then_mean_rate_matches_the_instantaneous_rate_profile) {
  // Independent check of the sub-step integration: the mean rate over a 5 ms interval equals
  // the trapezoid of the analytic rate up to O(dt^2 |alpha'|) + O(dt |omega x alpha|) terms.
  SimConfig c = noiseless(Scenario::tumble);
  c.duration_s = 120.0;
  ImuSimulator sim(c);
  ImuSample s;
  Eigen::Vector3d previous_omega = Eigen::Vector3d::Zero();
  double worst = 0.0;
  double peak = 0.0;
  while (sim.next(s)) {
    const Eigen::Vector3d trapezoid = 0.5 * (previous_omega + sim.state().omega_body_radps);
    worst = std::max(worst, (sim.state().mean_rate_body_radps - trapezoid).norm());
    peak = std::max(peak, sim.state().omega_body_radps.norm());
    previous_omega = sim.state().omega_body_radps;
  }
  EXPECT_GT(peak, 2.0);
  EXPECT_LT(worst, 5e-4);
}

// ---------------------------------------------------------------------------------------------
// Paper scenario

TEST(sim_paper, given_paper_scenario_then_timeline_is_18_rotations_of_10_s_one_axis_at_a_time) {
  SimConfig c = noiseless(Scenario::paper);
  ImuSimulator sim(c);
  struct Run {
    int axis;
    double sign;
    double start_s;
    double end_s;
    double angle_rad;
  };
  std::vector<Run> rotations;
  std::vector<double> pauses_s;
  double pause_start_s = 0.0;
  bool rotating = false;
  ImuSample s;
  double last_time_s = 0.0;
  while (sim.next(s)) {
    const Eigen::Vector3d w = sim.state().omega_body_radps;
    const double t_s = sim.state().time_s;
    int axis = -1;
    for (int i = 0; i < 3; ++i) {
      if (w[i] != 0.0) {
        ASSERT_EQ(axis, -1) << "two axes rotate at t = " << t_s;
        ASSERT_EQ(std::abs(w[i]), 0.5);
        axis = i;
      }
    }
    if (axis >= 0 && !rotating) {
      rotations.push_back({axis, w[axis] > 0 ? 1.0 : -1.0, t_s, t_s, 0.0});
      pauses_s.push_back(t_s - pause_start_s);
    }
    if (axis < 0 && rotating) pause_start_s = last_time_s;
    if (axis >= 0) {
      ASSERT_EQ(axis, rotations.back().axis);
      rotations.back().end_s = t_s;
    }
    if (!rotations.empty()) {
      rotations.back().angle_rad += sim.state().mean_rate_body_radps[rotations.back().axis] *
                                    sim.state().interval_s;
    }
    rotating = axis >= 0;
    last_time_s = t_s;
  }
  pauses_s.push_back(last_time_s - pause_start_s);
  EXPECT_EQ(sim.samples(), 80000);
  EXPECT_DOUBLE_EQ(last_time_s, 400.0);
  ASSERT_EQ(rotations.size(), 18u);
  const double dt_s = 1.0 / 200.0;
  for (std::size_t i = 0; i < rotations.size(); ++i) {
    SCOPED_TRACE("rotation " + std::to_string(i));
    EXPECT_EQ(rotations[i].axis, static_cast<int>(i / 6));
    EXPECT_EQ(rotations[i].sign, i % 2 == 0 ? 1.0 : -1.0);
    // First and last rotating samples lie within one interval inside the true switches.
    EXPECT_GT(rotations[i].end_s - rotations[i].start_s, 10.0 - 2.0 * dt_s - 1e-9);
    EXPECT_LE(rotations[i].end_s - rotations[i].start_s, 10.0 + 1e-9);
  }
  // Each rotation turns 5 rad; the angle integrated up to the next rotation's start (pause
  // included, rate 0) is exactly that, switching samples carrying their partial share.
  for (std::size_t i = 0; i + 1 < rotations.size(); ++i) {
    EXPECT_NEAR(rotations[i].angle_rad, rotations[i].sign * 5.0, 1e-9);
  }
  ASSERT_EQ(pauses_s.size(), 19u);
  // Measured between the rotating samples around each pause (or the run's ends).
  for (double p : pauses_s) {
    EXPECT_GE(p, 220.0 / 19.0 - 1e-9);
    EXPECT_LT(p, 220.0 / 19.0 + 2.0 * dt_s + 1e-9);
  }
  // Three +/- pairs per axis: the device ends where it started, level and facing +x.
  EXPECT_LT(rotation_error_rad(sim.attitude(), Eigen::Matrix3d::Identity()), 1e-9);
}

TEST(sim_paper, given_the_first_rotation_then_the_device_turned_5_rad_about_body_x) {
  // Independent of the simulator's integration: the attitude after +0.5 rad/s for 10 s about
  // x is the right-handed rotation by 5 rad about x, and the sensors see gravity and field
  // through it.
  SimConfig c = noiseless(Scenario::paper);
  ImuSimulator sim(c);
  const double second_pause_s = 220.0 / 19.0 + 10.0 + 1.0;
  ImuSample s;
  while (sim.next(s) && sim.state().time_s < second_pause_s) {
  }
  const Eigen::Matrix3d expected =
      Eigen::AngleAxisd(5.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_LT(rotation_error_rad(sim.attitude(), expected), 1e-12);
  const Eigen::Vector3d f_expected = expected.transpose() * Eigen::Vector3d(0.0, 0.0, kG);
  const Eigen::Vector3d m_expected = expected.transpose() * earth_field_nav_uT(50.0, 60.0);
  EXPECT_LT((vec(s.accel_mps2) - f_expected).norm(), 1e-11);
  EXPECT_LT((vec(s.mag_uT) - m_expected).norm(), 1e-11);
  // A right-handed turn about x takes the body y axis up (+g on y after +pi/2): f_y = g sin 5.
  EXPECT_NEAR(f_expected.y(), kG * std::sin(5.0), 1e-12);
}

TEST(sim_paper, given_a_sample_straddling_a_switch_then_gyro_carries_the_exact_partial_rate) {
  SimConfig c = noiseless(Scenario::paper);
  ImuSimulator sim(c);
  const double switch_s = 220.0 / 19.0;  // end of the first pause
  ImuSample s;
  while (sim.next(s)) {
    if (sim.state().time_s > switch_s) break;
  }
  const double fraction = (sim.state().time_s - switch_s) / sim.state().interval_s;
  ASSERT_GT(fraction, 0.0);
  ASSERT_LT(fraction, 1.0);
  EXPECT_NEAR(s.gyro_radps[0], 0.5 * fraction, 1e-12);
  EXPECT_EQ(s.gyro_radps[1], 0.0);
  EXPECT_EQ(s.gyro_radps[2], 0.0);
}

// ---------------------------------------------------------------------------------------------
// Lever arm

TEST(sim_lever_arm, given_constant_rate_then_accel_adds_exactly_the_centripetal_term) {
  SimConfig c = noiseless(Scenario::paper);
  c.lever_arm_m = Vec3d{0.1, 0.2, 0.3};
  c.rotation_rate_radps = 2.0;
  ImuSimulator sim(c);
  const Eigen::Vector3d r(0.1, 0.2, 0.3);
  ImuSample s;
  int checked = 0;
  while (sim.next(s)) {
    const Eigen::Vector3d w = sim.state().omega_body_radps;
    if (w.isZero(0.0)) continue;
    const Eigen::Vector3d gravity_term =
        sim.attitude().transpose() * Eigen::Vector3d(0.0, 0.0, kG);
    const Eigen::Vector3d centripetal = w.cross(w.cross(r));
    EXPECT_GT(centripetal.norm(), 0.4);  // 4 rad^2/s^2 * |r_perp| >= 0.1 m
    ASSERT_LT((vec(s.accel_mps2) - gravity_term - centripetal).norm(), 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 18 * 1990);
}

TEST(sim_lever_arm, given_smooth_motion_then_accel_adds_tangential_and_centripetal_terms) {
  // alpha is checked against a central difference of the instantaneous rates.
  SimConfig c = noiseless(Scenario::tumble);
  c.duration_s = 60.0;
  ImuSimulator sim(c);
  const Eigen::Vector3d r = vec(kTumbleLeverArm_m);
  EXPECT_EQ(sim.truth().lever_arm_m, r);
  struct Row {
    Eigen::Vector3d omega;
    Eigen::Vector3d accel_minus_gravity;
    Eigen::Matrix3d R;
    double t_s;
  };
  std::vector<Row> rows;
  ImuSample s;
  while (sim.next(s)) {
    rows.push_back({sim.state().omega_body_radps,
                    vec(s.accel_mps2) - sim.attitude().transpose() * Eigen::Vector3d(0, 0, kG),
                    sim.attitude(), sim.state().time_s});
  }
  double worst = 0.0;
  double largest_tangential = 0.0;
  for (std::size_t k = 1; k + 1 < rows.size(); ++k) {
    const Eigen::Vector3d alpha =
        (rows[k + 1].omega - rows[k - 1].omega) / (rows[k + 1].t_s - rows[k - 1].t_s);
    const Eigen::Vector3d w = rows[k].omega;
    const Eigen::Vector3d expected = alpha.cross(r) + w.cross(w.cross(r));
    worst = std::max(worst, (rows[k].accel_minus_gravity - expected).norm());
    largest_tangential = std::max(largest_tangential, alpha.cross(r).norm());
  }
  EXPECT_GT(largest_tangential, 0.1);
  // Central-difference error: dt^2/6 |alpha''| with |alpha''| of a few rad/s^4 over 0.1 m.
  EXPECT_LT(worst, 1e-4);
}

// ---------------------------------------------------------------------------------------------
// Sample timing

TEST(sim_mag_rate, given_mag_at_50_hz_and_gyro_at_200_hz_then_every_4th_row_has_mag) {
  SimConfig c = kDefaultSimConfig;
  c.scenario = Scenario::stationary;
  c.duration_s = 10.0;
  c.mag_rate_hz = 50.0;
  ImuSimulator sim(c);
  ImuSample s;
  long index = 0;
  long mags = 0;
  while (sim.next(s)) {
    ++index;
    EXPECT_TRUE(s.has_gyro());
    EXPECT_TRUE(s.has_accel());
    EXPECT_EQ(s.has_mag(), index % 4 == 0) << "row " << index;
    mags += s.has_mag() ? 1 : 0;
  }
  EXPECT_EQ(mags, 500);
  EXPECT_EQ(sim.truth().mag_rate_hz, 50.0);
}

TEST(sim_mag_rate, given_a_non_divisor_rate_then_mag_rows_are_those_nearest_its_instants) {
  SimConfig c = kDefaultSimConfig;
  c.scenario = Scenario::stationary;
  c.duration_s = 10.0;
  c.mag_rate_hz = 30.0;
  ImuSimulator sim(c);
  ImuSample s;
  long index = 0;
  long j = 0;
  while (sim.next(s)) {
    ++index;
    if (!s.has_mag()) continue;
    ++j;
    // Nominal magnetometer instant j/30 s is within half a gyro interval of this row.
    EXPECT_LE(std::abs(static_cast<double>(index) / 200.0 - static_cast<double>(j) / 30.0),
              0.5 / 200.0 + 1e-12);
  }
  EXPECT_EQ(j, 300);
}

TEST(sim_jitter, given_jitter_then_timestamps_are_monotonic_and_near_nominal) {
  SimConfig c = kDefaultSimConfig;
  c.scenario = Scenario::tumble;
  c.duration_s = 100.0;
  c.jitter_s = 0.0005;  // well inside the +-2 ms clip at 200 Hz
  ImuSimulator sim(c);
  ImuSample s;
  std::int64_t previous_ns = -1;
  long index = 0;
  MomentAccumulator deviation;
  while (sim.next(s)) {
    ++index;
    ASSERT_GT(s.time_ns, previous_ns);
    previous_ns = s.time_ns;
    const double e_s = units::ns_to_s(s.time_ns) - static_cast<double>(index) / 200.0;
    ASSERT_LE(std::abs(e_s), 0.4 / 200.0 + 1e-9);
    EXPECT_NEAR(sim.state().time_s, units::ns_to_s(s.time_ns), 1e-9);
    deviation.add(Eigen::Vector3d(e_s, 0, 0));
  }
  const Moments m = deviation.get();
  EXPECT_NEAR(m.stddev.x(), 0.0005, 5.0 * 0.0005 / std::sqrt(2.0 * static_cast<double>(m.n)));
  EXPECT_NEAR(m.mean.x(), 0.0, 5.0 * 0.0005 / std::sqrt(static_cast<double>(m.n)));
}

TEST(sim_jitter, given_extreme_jitter_then_clipping_keeps_timestamps_strictly_increasing) {
  SimConfig c = noiseless(Scenario::stationary);
  c.duration_s = 50.0;
  c.jitter_s = 1.0 / 200.0;
  ImuSimulator sim(c);
  ImuSample s;
  std::int64_t previous_ns = -1;
  while (sim.next(s)) {
    ASSERT_GE(s.time_ns - previous_ns, units::s_to_ns(0.2 / 200.0) - 1);
    previous_ns = s.time_ns;
  }
}

// ---------------------------------------------------------------------------------------------
// Bias random walk and magnetic disturbances

TEST(sim_bias_walk, given_a_random_walk_then_increments_have_the_configured_density) {
  SimConfig c = noiseless(Scenario::stationary);
  c.duration_s = 100.0;
  c.bias_radps = {0.1, 0.2, 0.3};
  c.bias_rw_radps_per_sqrt_s = 0.01;
  ImuSimulator sim(c);
  ImuSample s;
  Eigen::Vector3d previous = vec(c.bias_radps);
  MomentAccumulator increments;
  while (sim.next(s)) {
    // At rest without noise the gyro reads the bias of the sample's instant.
    ASSERT_LT((vec(s.gyro_radps) - sim.state().bias_radps).norm(), 1e-15);
    increments.add((sim.state().bias_radps - previous) / std::sqrt(sim.state().interval_s));
    previous = sim.state().bias_radps;
  }
  const Moments m = increments.get();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(m.stddev[i], 0.01, 5.0 * 0.01 / std::sqrt(2.0 * static_cast<double>(m.n)));
  }
  const SimTruth truth = sim.truth();
  EXPECT_EQ(truth.bias_initial_radps, vec(c.bias_radps));
  EXPECT_EQ(truth.bias_radps, sim.state().bias_radps);
  EXPECT_NE(truth.bias_radps, truth.bias_initial_radps);
}

TEST(sim_thermal, given_a_warming_sensor_then_the_offset_follows_its_temperature) {
  // GIVEN a noiseless resting sensor that warms from 20 °C by 10 °C with τ = 50 s, its offsets
  // changing by (1, −2, 0.5)e-3 rad/s per °C
  SimConfig c = noiseless(Scenario::stationary);
  c.duration_s = 100.0;
  c.bias_radps = {0.1, 0.2, 0.3};
  c.temperature_degC = 20.0;
  c.temperature_rise_degC = 10.0;
  c.temperature_time_constant_s = 50.0;
  c.bias_per_degC_radps = {1e-3, -2e-3, 5e-4};
  ImuSimulator sim(c);
  ImuSample s;
  while (sim.next(s)) {
    // THEN every sample reports T(t) = 20 + 10·(1 − e^(−t/50)), and reads b0 + k·(T − 20)
    ASSERT_TRUE(s.has_temperature());
    const double t_s = sim.state().time_s;
    ASSERT_NEAR(s.temperature_degC, 20.0 + 10.0 * (1.0 - std::exp(-t_s / 50.0)), 1e-12);
    const Eigen::Vector3d expected = vec(c.bias_radps) + vec(c.bias_per_degC_radps) * (s.temperature_degC - 20.0);
    ASSERT_LT((vec(s.gyro_radps) - expected).norm(), 1e-15);
  }
  // AND the truth has the final temperature, the slope and the final offset
  const SimTruth truth = sim.truth();
  EXPECT_TRUE(truth.reports_temperature);
  EXPECT_EQ(truth.temperature_initial_degC, 20.0);
  EXPECT_NEAR(truth.temperature_degC, 20.0 + 10.0 * (1.0 - std::exp(-2.0)), 1e-9);
  EXPECT_EQ(truth.bias_per_degC_radps, vec(c.bias_per_degC_radps));
  EXPECT_LT((truth.bias_radps - (vec(c.bias_radps) + truth.bias_per_degC_radps * (truth.temperature_degC - 20.0))).norm(),
            1e-15);
}

TEST(sim_thermal, given_a_thermal_slope_without_a_temperature_then_config_error) {
  SimConfig c;
  c.bias_per_degC_radps = {1e-3, 0.0, 0.0};
  EXPECT_THROW(validate(c), imucal::ConfigError);
  c.temperature_degC = 25.0;
  EXPECT_NO_THROW(validate(c));
}

TEST(sim_disturbance, given_episodes_then_field_changes_exactly_inside_them) {
  SimConfig c = noiseless(Scenario::stationary);
  c.duration_s = 120.0;
  c.disturbances = 4;
  ImuSimulator sim(c);
  const SimTruth truth = sim.truth();
  ASSERT_EQ(truth.disturbances.size(), 4u);
  for (const DisturbanceEpisode& e : truth.disturbances) {
    EXPECT_GE(e.end_s - e.start_s, 2.0);
    EXPECT_LE(e.end_s - e.start_s, 5.0);
    EXPECT_GE(e.start_s, 0.0);
    EXPECT_LE(e.end_s, 120.0);
    EXPECT_GE(e.field_nav_uT.norm(), 5.0);
    EXPECT_LE(e.field_nav_uT.norm(), 20.0);
  }
  const Eigen::Vector3d earth = earth_field_nav_uT(50.0, 60.0);
  ImuSample s;
  long disturbed = 0;
  while (sim.next(s)) {
    Eigen::Vector3d expected = earth;
    for (const DisturbanceEpisode& e : truth.disturbances) {
      if (e.active_at(sim.state().time_s)) expected += e.field_nav_uT;
    }
    ASSERT_LT((vec(s.mag_uT) - expected).norm(), 1e-12) << "t = " << sim.state().time_s;
    disturbed += (expected - earth).norm() > 0.0 ? 1 : 0;
  }
  EXPECT_GT(disturbed, 4 * 2 * 200 / 2);  // episodes may overlap
}

// ---------------------------------------------------------------------------------------------
// Tumble scenario

TEST(sim_tumble, given_tumble_then_motion_breaks_rates_and_attitudes_are_as_documented) {
  SimConfig c = noiseless(Scenario::tumble);
  ImuSimulator sim(c);
  ImuSample s;
  Eigen::Vector3d axis_peak = Eigen::Vector3d::Zero();
  double first_motion_s = -1.0;
  double last_motion_s = 0.0;
  std::vector<double> breaks_s;
  double rest_since_s = 0.0;
  bool moving = false;
  Eigen::Vector3d up_min = Eigen::Vector3d::Constant(1.0);
  Eigen::Vector3d up_max = Eigen::Vector3d::Constant(-1.0);
  while (sim.next(s)) {
    const Eigen::Vector3d w = sim.state().omega_body_radps;
    const double t_s = sim.state().time_s;
    axis_peak = axis_peak.cwiseMax(w.cwiseAbs());
    const bool now_moving = !w.isZero(0.0);
    if (now_moving && !moving) {
      breaks_s.push_back(t_s - rest_since_s);
      if (first_motion_s < 0.0) first_motion_s = t_s;
    }
    if (!now_moving && moving) rest_since_s = t_s;
    if (now_moving) last_motion_s = t_s;
    moving = now_moving;
    const Eigen::Vector3d up_body = vec(s.accel_mps2).normalized();
    up_min = up_min.cwiseMin(up_body);
    up_max = up_max.cwiseMax(up_body);
  }
  EXPECT_EQ(sim.samples(), 300 * 200);
  EXPECT_GE(first_motion_s, 3.0);
  EXPECT_LE(first_motion_s, 6.0 + 0.005);
  EXPECT_LE(last_motion_s, 300.0 - 3.0);
  ASSERT_GE(breaks_s.size(), 10u);
  for (double b : breaks_s) {
    EXPECT_GE(b, 3.0 - 0.005);
    EXPECT_LE(b, 6.0 + 0.005);
  }
  const double peak = axis_peak.maxCoeff();
  EXPECT_GE(peak, 2.0 / std::sqrt(3.0));
  EXPECT_LE(peak, 4.0);
  EXPECT_GT(axis_peak.minCoeff(), 0.5);  // every axis excited
  // Many attitudes: gravity has been seen on both sides of every body axis.
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(up_min[i], -0.5);
    EXPECT_GT(up_max[i], 0.5);
  }
}

// ---------------------------------------------------------------------------------------------
// Truth JSON

TEST(sim_truth_json, given_truth_when_written_and_read_then_it_round_trips_with_spec_keys) {
  SimConfig c = kDefaultSimConfig;
  c.scenario = Scenario::tumble;
  c.duration_s = 30.0;
  c.scale = {1.05, 0.95, 1.10};
  c.bias_radps = {0.02, -0.03, 0.015};
  c.misalignment_rad = 0.002;
  c.bias_rw_radps_per_sqrt_s = 1e-4;
  c.disturbances = 2;
  c.mag_rate_hz = 100.0;
  c.jitter_s = 1e-4;
  c.seed = 7;
  c.accel_bias_mps2 = {0.1, -0.2, 0.15};
  c.accel_scale = {1.01, 0.99, 1.005};
  c.hard_iron_uT = {12.0, -7.5, 30.0};
  c.soft_iron = 0.03;
  ImuSimulator sim(c);
  ImuSample s;
  while (sim.next(s)) {
  }
  const SimTruth truth = sim.truth();
  TempDir dir;
  const std::string path = dir.file("truth.json");
  write_truth_json(truth, path);
  const SimTruth back = read_truth_json(path);
  EXPECT_EQ(back.scenario, Scenario::tumble);
  EXPECT_EQ(back.seed, 7u);
  EXPECT_EQ(back.rate_hz, 200.0);
  EXPECT_EQ(back.duration_s, 30.0);
  EXPECT_EQ(back.samples, 6000);
  EXPECT_EQ(back.matrix, truth.matrix);
  EXPECT_EQ(back.scale, truth.scale);
  EXPECT_EQ(back.scale, Eigen::Vector3d(1.05, 0.95, 1.10));
  EXPECT_EQ(back.bias_radps, truth.bias_radps);
  EXPECT_EQ(back.bias_initial_radps, Eigen::Vector3d(0.02, -0.03, 0.015));
  EXPECT_EQ(back.gyro_noise_radps, 0.005);
  EXPECT_EQ(back.accel_noise_mps2, 0.02);
  EXPECT_EQ(back.mag_noise_uT, 0.2);
  EXPECT_EQ(back.lever_arm_m, vec(kTumbleLeverArm_m));
  EXPECT_EQ(back.field_uT, 50.0);
  EXPECT_EQ(back.dip_deg, 60.0);
  EXPECT_EQ(back.mag_rate_hz, 100.0);
  EXPECT_EQ(back.jitter_s, 1e-4);
  ASSERT_EQ(back.disturbances.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.disturbances[i].start_s, truth.disturbances[i].start_s);
    EXPECT_EQ(back.disturbances[i].end_s, truth.disturbances[i].end_s);
    EXPECT_EQ(back.disturbances[i].field_nav_uT, truth.disturbances[i].field_nav_uT);
  }
  EXPECT_EQ(back.accel_bias_mps2, Eigen::Vector3d(0.1, -0.2, 0.15));
  EXPECT_EQ(back.accel_scale, Eigen::Vector3d(1.01, 0.99, 1.005));
  EXPECT_EQ(back.hard_iron_uT, Eigen::Vector3d(12.0, -7.5, 30.0));
  EXPECT_EQ(back.soft_iron, truth.soft_iron);
  EXPECT_NE(truth.soft_iron, Eigen::Matrix3d::Identity());
  // Off-diagonal misalignment present, diagonal exactly the scale.
  EXPECT_NE(truth.matrix(0, 1), 0.0);
  EXPECT_EQ(truth.matrix.diagonal(), truth.scale);

  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* key : {"scenario", "seed", "rate_hz", "duration_s", "scale", "bias_radps",
                          "bias_initial_radps", "matrix", "noise", "lever_arm_m", "field_uT",
                          "dip_deg", "mag_rate_hz", "jitter_s", "disturbances",
                          "accel_bias_mps2", "accel_scale", "hard_iron_uT", "soft_iron"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["scenario"], "tumble");
  EXPECT_EQ(j["matrix"].size(), 3u);
  EXPECT_EQ(j["matrix"][1].size(), 3u);
  EXPECT_EQ(j["soft_iron"].size(), 3u);
  EXPECT_EQ(j["soft_iron"][2].size(), 3u);
  EXPECT_TRUE(j["noise"].contains("gyro_radps"));
  EXPECT_TRUE(j["disturbances"][0].contains("field_uT"));
  // Nothing but the target is left in the directory.
  EXPECT_EQ(std::distance(fs::directory_iterator(fs::path(path).parent_path()), {}), 1);
}

TEST(sim_truth_json, given_a_file_without_accel_and_mag_errors_when_read_then_they_are_perfect) {
  // GIVEN a truth file written before the accelerometer and magnetometer errors were simulated
  ImuSimulator sim(kDefaultSimConfig);
  TempDir dir;
  const std::string path = dir.file("old.json");
  write_truth_json(sim.truth(), path);
  nlohmann::json j = nlohmann::json::parse(std::ifstream(path));
  for (const char* key : {"accel_bias_mps2", "accel_scale", "hard_iron_uT", "soft_iron"})
    j.erase(key);
  std::ofstream(path) << j.dump(2);

  // WHEN read
  const SimTruth back = read_truth_json(path);

  // THEN those sensors read as without error
  EXPECT_EQ(back.accel_bias_mps2, Eigen::Vector3d::Zero());
  EXPECT_EQ(back.accel_scale, Eigen::Vector3d::Ones());
  EXPECT_EQ(back.hard_iron_uT, Eigen::Vector3d::Zero());
  EXPECT_EQ(back.soft_iron, Eigen::Matrix3d::Identity());

  // AND a malformed one is an error naming it
  j["soft_iron"] = {{1.0, 0.0, 0.0}, {0.0, 1.0}, {0.0, 0.0, 1.0}};
  std::ofstream(path) << j.dump(2);
  try {
    read_truth_json(path);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("soft_iron/1/"));
  }
}

TEST(sim_truth_json, given_a_broken_file_when_read_then_input_error_names_file_and_key) {
  TempDir dir;
  const std::string path = dir.file("bad.json");
  std::ofstream(path) << R"({"scenario":"paper","seed":1,"rate_hz":200})";
  try {
    read_truth_json(path);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr("duration_s"));
  }
  EXPECT_THROW(read_truth_json(dir.file("missing.json")), InputError);
}

}  // namespace
}  // namespace imucal::sim

// -------------------------------------------------------------------------------------------------
// The command-line parser and `imucal sim` itself

namespace imucal::cli {
namespace {

using ::testing::HasSubstr;

// argv from literal strings (the parser never writes through argv).
class Argv {
 public:
  explicit Argv(std::vector<std::string> args) : args_(std::move(args)) {
    for (std::string& a : args_) pointers_.push_back(a.data());
    pointers_.push_back(nullptr);
  }
  int argc() const { return static_cast<int>(args_.size()); }
  char** argv() { return pointers_.data(); }

 private:
  std::vector<std::string> args_;
  std::vector<char*> pointers_;
};

constexpr OptionSpec kSpecs[] = {
    {"--rate-hz"}, {"--scale"}, {"--output", true, "-o"}, {"--flag", false}, {"--count"}};

TEST(sim_cli_args, given_both_value_forms_then_values_vectors_and_positionals_parse) {
  Argv a({"sim", "paper", "--rate-hz", "+100.5", "--scale=1,0.95,-1e-3", "-o", "-", "--flag",
          "--count", "7", "--", "--not-an-option"});
  const ParsedArgs args(a.argc(), a.argv(), kSpecs);
  EXPECT_EQ(args.get_double("--rate-hz"), 100.5);
  EXPECT_EQ(args.get_vec3("--scale"), (std::array<double, 3>{1.0, 0.95, -1e-3}));
  EXPECT_EQ(args.value("--output"), "-");
  EXPECT_TRUE(args.has("--flag"));
  EXPECT_EQ(args.get_int("--count"), 7);
  EXPECT_FALSE(args.get_double("--missing").has_value());
  ASSERT_EQ(args.positionals().size(), 2u);
  EXPECT_EQ(args.positionals()[0], "paper");
  EXPECT_EQ(args.positionals()[1], "--not-an-option");
}

TEST(sim_cli_args, given_bad_arguments_then_config_error_names_the_option) {
  const struct {
    std::vector<std::string> args;
    const char* expected;
  } cases[] = {
      {{"sim", "--bogus", "1"}, "--bogus"},
      {{"sim", "--rate-hz"}, "--rate-hz: needs a value"},
      {{"sim", "--flag=1"}, "--flag: takes no value"},
      {{"sim", "--rate-hz", "1", "--rate-hz", "2"}, "--rate-hz: given more than once"},
  };
  for (const auto& k : cases) {
    Argv a(k.args);
    try {
      ParsedArgs args(a.argc(), a.argv(), kSpecs);
      ADD_FAILURE() << "no error for " << k.expected;
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr(k.expected));
    }
  }
  for (const char* text : {"", "abc", "1.5x", "nan", "inf", "1e999", " 1"}) {
    EXPECT_THROW(parse_double(text, "--x"), ConfigError) << "'" << text << "'";
  }
  EXPECT_THROW(parse_vec3("1,2", "--scale"), ConfigError);
  EXPECT_THROW(parse_vec3("1,2,3,4", "--scale"), ConfigError);
  EXPECT_THROW(parse_vec3("1,,3", "--scale"), ConfigError);
  EXPECT_THROW(parse_uint("-1", "--seed"), ConfigError);
  EXPECT_THROW(parse_int("2.5", "--n"), ConfigError);
  try {
    parse_double("fast", "--rate-hz");
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--rate-hz"));
    EXPECT_THAT(e.what(), HasSubstr("'fast'"));
  }
}

TEST(sim_cli, given_sim_command_when_run_then_csv_and_truth_match_the_library) {
  sim::TempDir dir;
  const std::string csv = dir.file("out.csv");
  const std::string truth = dir.file("truth.json");
  Argv a({"sim", "tumble", "--duration-s=20", "--seed", "5", "--mag-rate-hz", "50",
          "--scale", "1.05,0.95,1.1", "--bias-radps", "0.02,-0.03,0.015", "--jitter-s", "1e-3",
          "-o", csv, "--truth", truth});
  ASSERT_EQ(run_sim(a.argc(), a.argv()), 0);

  sim::SimConfig c = sim::kDefaultSimConfig;
  c.scenario = sim::Scenario::tumble;
  c.duration_s = 20.0;
  c.seed = 5;
  c.mag_rate_hz = 50.0;
  c.scale = {1.05, 0.95, 1.1};
  c.bias_radps = {0.02, -0.03, 0.015};
  c.jitter_s = 1e-3;
  sim::ImuSimulator sim(c);
  io::SampleCsvReader reader(csv);
  ImuSample expected;
  ImuSample got;
  while (sim.next(expected)) {
    ASSERT_TRUE(reader.next(got));
    ASSERT_EQ(got.time_ns, expected.time_ns);
    ASSERT_EQ(got.present, expected.present);
    ASSERT_EQ(got.gyro_radps, expected.gyro_radps);
    ASSERT_EQ(got.accel_mps2, expected.accel_mps2);
    if (expected.has_mag()) {
      ASSERT_EQ(got.mag_uT, expected.mag_uT);
    }
  }
  EXPECT_FALSE(reader.next(got));
  EXPECT_EQ(sim::read_truth_json(truth).bias_radps, sim.truth().bias_radps);
}

TEST(sim_cli, given_accel_and_mag_error_options_then_the_truth_has_them) {
  // GIVEN accelerometer and magnetometer errors on the command line
  sim::TempDir dir;
  const std::string csv = dir.file("out.csv");
  const std::string truth = dir.file("truth.json");
  Argv a({"sim", "static", "--duration-s=2", "--accel-bias-mps2", "0.1,-0.2,0.3",
          "--accel-scale=1.01,0.99,1.02", "--hard-iron-uT", "10,-5,2.5", "--soft-iron", "0.02",
          "-o", csv, "--truth", truth});

  // WHEN the command runs
  ASSERT_EQ(run_sim(a.argc(), a.argv()), 0);

  // THEN its truth is the library's for the same configuration
  sim::SimConfig c = sim::kDefaultSimConfig;
  c.scenario = sim::Scenario::stationary;
  c.duration_s = 2.0;
  c.accel_bias_mps2 = {0.1, -0.2, 0.3};
  c.accel_scale = {1.01, 0.99, 1.02};
  c.hard_iron_uT = {10.0, -5.0, 2.5};
  c.soft_iron = 0.02;
  const sim::SimTruth expected = sim::ImuSimulator(c).truth();
  const sim::SimTruth got = sim::read_truth_json(truth);
  EXPECT_EQ(got.accel_bias_mps2, Eigen::Vector3d(0.1, -0.2, 0.3));
  EXPECT_EQ(got.accel_scale, Eigen::Vector3d(1.01, 0.99, 1.02));
  EXPECT_EQ(got.hard_iron_uT, Eigen::Vector3d(10.0, -5.0, 2.5));
  EXPECT_EQ(got.soft_iron, expected.soft_iron);
}

TEST(sim_cli, given_usage_errors_then_exit_code_is_2) {
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"sim"},
                                             {"sim", "spin"},
                                             {"sim", "paper", "tumble"},
                                             {"sim", "paper", "--rate-hz", "fast"},
                                             {"sim", "paper", "--gyro-noise-radps", "-1"},
                                             {"sim", "paper", "--accel-scale", "1,1"},
                                             {"sim", "paper", "--soft-iron", "0.5"},
                                             {"sim", "paper", "--hard-iron-uT", "1,x,2"},
                                             {"sim", "paper", "--unknown"}}) {
    Argv a(args);
    testing::internal::CaptureStderr();
    const int rc = run_sim(a.argc(), a.argv());
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(rc, 2) << args.back();
    EXPECT_THAT(err, HasSubstr("imucal sim: "));
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  Argv help({"sim", "--help"});
  testing::internal::CaptureStdout();
  EXPECT_EQ(run_sim(help.argc(), help.argv()), 0);
  EXPECT_THAT(testing::internal::GetCapturedStdout(), HasSubstr("usage: imucal sim SCENARIO"));
}

}  // namespace
}  // namespace imucal::cli
