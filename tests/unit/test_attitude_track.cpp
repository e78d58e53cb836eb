// AttitudeTrack's stretch: appended ticks, integration at another θ, propagation into the state
// and the offset's process noise (docs/robust_filter.md §3.1, eq. 3.2, 6.2, 6.7).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "filter/attitude_track.hpp"
#include "math/so3.hpp"

using namespace imucal;
using namespace imucal::filter;
using Track = AttitudeTrack<6, 0>;

namespace {

constexpr double kTrackTick_s = 0.005;

std::vector<GyroTick> turning_ticks(int n) {
  std::vector<GyroTick> ticks;
  for (int k = 0; k < n; ++k) {
    const double t = k * kTrackTick_s;
    ticks.push_back(GyroTick{Eigen::Vector3d(0.8 * std::sin(t), 1.2, -0.5 + 0.3 * std::cos(2.0 * t)), kTrackTick_s});
  }
  return ticks;
}

Track track_with_prior() {
  Track track;
  track.theta << 1.02, 0.97, 1.01, 0.01, -0.02, 0.005;  // W's diagonal, then b
  track.P.diagonal() << 1e-6, 1e-6, 1e-6, 1e-4, 1e-4, 1e-4, 1e-6, 1e-6, 1e-6;
  track.attitude_valid = true;
  track.pending_ticks.reserve(1024);
  return track;
}

}  // namespace

TEST(attitude_track, a_deferred_stretch_has_the_geometry_of_an_integrated_one) {
  // GIVEN the same 2 s of turning appended to two tracks, once integrated tick by tick and
  // once deferred
  const std::vector<GyroTick> ticks = turning_ticks(400);
  Track now = track_with_prior();
  Track deferred = track_with_prior();
  now.append(ticks.data(), static_cast<int>(ticks.size()), 1e-6);
  deferred.append(ticks.data(), static_cast<int>(ticks.size()), 1e-6, true);
  EXPECT_TRUE(deferred.pending_deferred);
  // WHEN the deferred one is integrated at its θ
  deferred.ensure_integrated();
  // THEN both have the same rotation and Jacobian (to rounding), noise, duration and angle
  EXPECT_LT(so3::log(now.pending.delta_R.transpose() * deferred.pending.delta_R).norm(), 1e-12);
  EXPECT_LT((now.pending.jacobian() - deferred.pending.jacobian()).norm(), 1e-10);
  EXPECT_DOUBLE_EQ(now.pending.noise_var_rad2, deferred.pending.noise_var_rad2);
  EXPECT_DOUBLE_EQ(now.pending.duration_s, deferred.pending.duration_s);
  EXPECT_DOUBLE_EQ(now.pending.rotation_rad, deferred.pending.rotation_rad);
}

TEST(attitude_track, the_stretch_integrated_at_another_theta_follows_its_first_order_form) {
  // GIVEN a stretch integrated at the track's θ
  const std::vector<GyroTick> ticks = turning_ticks(400);
  Track track = track_with_prior();
  track.append(ticks.data(), static_cast<int>(ticks.size()), 0.0);
  // WHEN it is integrated again at θ moved by 1e-4
  Track::Params moved = track.theta;
  moved.array() += 1e-4;
  GyroPreintegration<6> again;
  track.integrate_stretch(moved, again);
  // THEN ΔR(θ + δ) ≈ ΔR(θ)·Exp(J·δ), to second order in the 1e-3 rad correction (< 1e-6 rad)
  const Eigen::Matrix3d first_order = track.pending.delta_R * so3::exp(track.pending.jacobian() * (moved - track.theta));
  EXPECT_LT(so3::log(first_order.transpose() * again.delta_R).norm(), 1e-6);
  // AND the integration elsewhere leaves the stretch as it was
  EXPECT_EQ(track.pending_ticks.size(), ticks.size());
}

TEST(attitude_track, propagation_carries_the_stretch_into_the_attitude_and_its_covariance) {
  // GIVEN a track with a stretch of 2 s
  const std::vector<GyroTick> ticks = turning_ticks(400);
  Track track = track_with_prior();
  track.append(ticks.data(), static_cast<int>(ticks.size()), 1e-6);
  const Eigen::Matrix3d delta_R = track.pending.delta_R;
  const Eigen::Matrix<double, 3, 6> J = track.pending.jacobian();
  const TrackNoise noise{0.0, 2e-4};
  const double stretch_var = track.stretch_noise_var_rad2(noise);
  const Covariance<9> P_before = track.P;
  // WHEN it is propagated without a fix
  track.propagate(0.0, noise);
  // THEN the attitude has turned by the stretch, which is now empty
  EXPECT_LT(so3::log(delta_R.transpose() * track.R_nav_from_body).norm(), 1e-12);
  EXPECT_EQ(track.pending.duration_s, 0.0);
  EXPECT_TRUE(track.pending_ticks.empty());
  // AND P_φφ = ΔRᵀ P_φφ ΔR + J P_θθ Jᵀ + σ²_stretch·I (P_φθ was 0), P_φθ = J P_θθ (eq. 3.2)
  const Eigen::Matrix<double, 6, 6> P_theta = P_before.block<6, 6>(3, 3);
  const Eigen::Matrix3d expected = delta_R.transpose() * P_before.topLeftCorner<3, 3>() * delta_R +
                                   J * P_theta * J.transpose() + Eigen::Matrix3d::Identity() * stretch_var;
  EXPECT_LT((track.P.topLeftCorner<3, 3>() - expected).norm(), 1e-15);
  EXPECT_LT((track.P.block<3, 6>(0, 3) - J * P_theta).norm(), 1e-15);
  EXPECT_EQ((track.P.block<6, 6>(3, 3) - P_theta).norm(), 0.0);
  // AND the model-error term grows with the angle turned: 2e-4 per radian
  EXPECT_GT(stretch_var, std::pow(2e-4 * 2.0 * 1.2, 2));
}

TEST(attitude_track, the_offset_walks_by_its_random_walk_between_updates) {
  // GIVEN a track last given process noise at t = 10 s
  Track track = track_with_prior();
  track.last_process_noise_time_s = 10.0;
  const Covariance<9> before = track.P;
  // WHEN 25 s later process noise of 1e-4 rad/s/√s is added, and again at the same moment
  const TrackNoise noise{1e-4, 0.0};
  track.add_process_noise(35.0, noise);
  track.add_process_noise(35.0, noise);
  // THEN each offset's variance has grown by q²·Δt once, and nothing else has changed
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(track.P(6 + i, 6 + i), before(6 + i, 6 + i) + 1e-8 * 25.0);
  Covariance<9> rest = track.P - before;
  rest.block<3, 3>(6, 6).setZero();
  EXPECT_EQ(rest.norm(), 0.0);
}

TEST(attitude_track, a_change_of_temperature_adds_the_slopes_uncertainty_to_the_offsets) {
  // GIVEN a track whose process noise was last added at 25 °C
  Track track = track_with_prior();
  track.last_process_noise_time_s = 10.0;
  track.last_process_noise_temperature_degC = 25.0;
  const Covariance<9> before = track.P;
  // WHEN the sensor has warmed to 30 °C with thermal slopes known to (1, 2, 4)e-4 rad/s/°C, and
  // the noise is added again at the same moment and temperature
  TrackNoise noise{0.0, 0.0};
  noise.offset_slope_sigma_radps_per_degC = Eigen::Vector3d(1e-4, 2e-4, 4e-4);
  noise.temperature_degC = 30.0;
  track.add_process_noise(10.0, noise);
  track.add_process_noise(10.0, noise);
  // THEN each offset's variance has grown once by (σ_k·ΔT)² (eq. 6.7), and nothing else
  for (int i = 0; i < 3; ++i) {
    const double grown = noise.offset_slope_sigma_radps_per_degC[i] * 5.0;
    EXPECT_NEAR(track.P(6 + i, 6 + i), before(6 + i, 6 + i) + grown * grown, 1e-18);
  }
  Covariance<9> rest = track.P - before;
  rest.block<3, 3>(6, 6).setZero();
  EXPECT_EQ(rest.norm(), 0.0);
}

TEST(attitude_track, without_an_attitude_nothing_is_appended) {
  // GIVEN a track that has dropped its attitude
  Track track = track_with_prior();
  track.drop_attitude();
  const std::vector<GyroTick> ticks = turning_ticks(10);
  // WHEN ticks arrive
  track.append(ticks.data(), 10, 1e-6);
  // THEN the stretch stays empty: there is nothing to carry
  EXPECT_TRUE(track.pending_ticks.empty());
  EXPECT_EQ(track.pending.duration_s, 0.0);
}
