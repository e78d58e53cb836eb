// The iterated update at the end of a stretch (docs/robust_filter.md §3.3, §3.4, eq. 3.7, 3.8).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "filter/stretch_update.hpp"
#include "math/so3.hpp"

using namespace imucal;
using namespace imucal::filter;

namespace {

constexpr double kStretchTick_s = 0.005;
constexpr double kFixSigma_rad = 1e-3;
const Eigen::Vector3d kGravityReading_mps2(0.0, 0.0, 9.80665);  // level at the anchor
const Eigen::Vector3d kFieldReading_uT(25.0, 0.0, -43.3);       // 60° dip

// A track anchored at rest (body = nav), believing the gyro perfect, with a wide prior on W and
// an offset known to 1e-5 rad/s (as the zero-rate updates know it: a single turn cannot tell
// the scale from the offset); its references are the anchor's readings.
template <int kRef>
AttitudeTrack<6, kRef> anchored_track() {
  AttitudeTrack<6, kRef> track;
  track.theta << 1.0, 1.0, 1.0, 0.0, 0.0, 0.0;
  track.P.setZero();
  track.P.template block<3, 3>(3, 3).diagonal().setConstant(0.1 * 0.1);    // W
  track.P.template block<3, 3>(6, 6).diagonal().setConstant(1e-5 * 1e-5);  // b, rad/s
  track.attitude_valid = true;
  track.gravity_nav = NavDirection{Eigen::Matrix3d::Identity(), kGravityReading_mps2};
  track.mag_nav = NavDirection{Eigen::Matrix3d::Identity(), kFieldReading_uT};
  track.has_gravity_nav = track.has_mag_nav = true;
  track.pending_ticks.reserve(1 << 15);
  return track;
}

// A turn about a body axis (0, 1, 2) by angle_rad, 1 s per π/2, as a gyro whose scale on that
// axis is `scale` measures it; returns the true rotation from the start's body to the end's.
template <int kRef>
Eigen::Matrix3d turn(AttitudeTrack<6, kRef>& track, int axis, double angle_rad, double scale) {
  const double duration_s = angle_rad / (M_PI / 2.0);
  const int ticks = static_cast<int>(std::lround(duration_s / kStretchTick_s));
  const Eigen::Vector3d rate_radps = Eigen::Vector3d::Unit(axis) * (angle_rad / (ticks * kStretchTick_s));
  std::vector<GyroTick> stretch(ticks, GyroTick{scale * rate_radps, kStretchTick_s});
  track.append(stretch.data(), ticks, 0.0);
  return so3::exp(Eigen::Vector3d::Unit(axis) * angle_rad);
}

template <int kRef>
std::array<DirectionFix, 2> exact_fixes(const AttitudeTrack<6, kRef>& track, const Eigen::Matrix3d& R_true,
                                        AdaptiveNoiseScale& gravity_scale, AdaptiveNoiseScale& mag_scale) {
  const double var = kFixSigma_rad * kFixSigma_rad;
  return {DirectionFix{R_true.transpose() * kGravityReading_mps2, &track.gravity_nav, ReferenceSensor::accel, var,
                       &gravity_scale},
          DirectionFix{R_true.transpose() * kFieldReading_uT, &track.mag_nav, ReferenceSensor::mag, var, &mag_scale}};
}

template <int kRef>
StretchUpdateOptions<kRef> update_options() {
  StretchUpdateOptions<kRef> o;
  o.noise = TrackNoise{0.0, 0.0};
  o.chi2_gate = 16.0;
  o.with_ref = kRef > 0;
  return o;
}

}  // namespace

TEST(stretch_update, a_turn_with_exact_fixes_teaches_the_scale_of_its_axis) {
  // GIVEN a gyro reading 5 % high on z, turned by 90° about z, with exact gravity and field
  // fixes at both ends
  AttitudeTrack<6, 0> track = anchored_track<0>();
  const Eigen::Matrix3d R_true = turn(track, 2, M_PI / 2.0, 1.05);
  AdaptiveNoiseScale gravity_scale, mag_scale;
  const auto fixes = exact_fixes(track, R_true, gravity_scale, mag_scale);
  // WHEN the track is updated
  const StretchUpdateResult result =
      iterated_stretch_update<6, 0, 2, 0>(track, fixes, track.theta, {}, update_options<0>());
  // THEN it is accepted, W_z is 1/1.05 within 3σ, and that σ is far below the prior's 0.1
  ASSERT_EQ(result, StretchUpdateResult::accepted);
  const double sigma_wz = std::sqrt(track.P(5, 5));
  EXPECT_LT(sigma_wz, 0.01);
  EXPECT_NEAR(track.theta[2], 1.0 / 1.05, 3.0 * sigma_wz);
  // AND the attitude is the true one within the fixes' σ, and the stretch is consumed
  EXPECT_LT(so3::log(R_true.transpose() * track.R_nav_from_body).norm(), 3.0 * kFixSigma_rad);
  EXPECT_TRUE(track.pending_ticks.empty());
}

TEST(stretch_update, a_long_turn_far_from_the_linearisation_still_converges) {
  // GIVEN 10 turns about z (62.8 rad) read 3 % high: the gyro's integrated attitude is 1.9 rad
  // off at the end, far beyond the first-order correction of a single step
  AttitudeTrack<6, 0> track = anchored_track<0>();
  const Eigen::Matrix3d R_true = turn(track, 2, 20.0 * M_PI, 1.03);
  AdaptiveNoiseScale gravity_scale, mag_scale;
  const auto fixes = exact_fixes(track, R_true, gravity_scale, mag_scale);
  // WHEN the track is updated, starting from a θ within the prior's basin (0.3 % off: the
  // bootstrap's role in the calibrator)
  AttitudeTrack<6, 0>::Params start = track.theta;
  start[2] = 1.0 / 1.03 * 1.003;
  auto o = update_options<0>();
  o.chi2_gate = 1e6;  // the innovation at the prior's mean is 1.9 rad: a wide gate for this test
  const StretchUpdateResult result = iterated_stretch_update<6, 0, 2, 0>(track, fixes, start, {}, o);
  // THEN the iterations end at the truth: W_z within 3σ of 1/1.03, σ ≈ 1e-3/62.8
  ASSERT_EQ(result, StretchUpdateResult::accepted);
  const double sigma_wz = std::sqrt(track.P(5, 5));
  EXPECT_LT(sigma_wz, 1e-4);
  EXPECT_NEAR(track.theta[2], 1.0 / 1.03, 3.0 * sigma_wz);
}

TEST(stretch_update, a_fix_that_disagrees_beyond_the_gate_changes_nothing) {
  // GIVEN a turn of 90° whose field fix is off by 30° (a disturbance)
  AttitudeTrack<6, 0> track = anchored_track<0>();
  const Eigen::Matrix3d R_true = turn(track, 2, M_PI / 2.0, 1.0);
  AdaptiveNoiseScale gravity_scale, mag_scale;
  auto fixes = exact_fixes(track, R_true, gravity_scale, mag_scale);
  fixes[1].reading = so3::exp(Eigen::Vector3d(0.0, 0.0, 0.5236)) * fixes[1].reading;
  const AttitudeTrack<6, 0> before = track;
  // WHEN the track is updated
  const StretchUpdateResult result =
      iterated_stretch_update<6, 0, 2, 0>(track, fixes, track.theta, {}, update_options<0>());
  // THEN the gate refuses it: θ, P and the stretch are as they were (the caller propagates)
  EXPECT_EQ(result, StretchUpdateResult::gated);
  EXPECT_TRUE(track.theta == before.theta);
  EXPECT_TRUE(track.P == before.P);
  EXPECT_EQ(track.pending_ticks.size(), before.pending_ticks.size());
  // AND the field's noise scale has learnt that its innovations were too large
  EXPECT_GT(mag_scale.lambda, 1.0);
}

TEST(stretch_update, a_considered_reference_error_counts_in_the_innovation_but_never_moves) {
  // GIVEN a track carrying accelerometer offsets with a prior σ of 0.1 m/s² (a tilt of 0.01
  // rad), a turn of 90° about x with exact fixes, and the offsets considered only
  constexpr int kRef = ReferenceErrorModel::kDiagonalParams;
  using Track = AttitudeTrack<6, kRef>;
  Track track = anchored_track<kRef>();
  for (int i = 0; i < 3; ++i) track.P(Track::kRefAt + i, Track::kRefAt + i) = 0.1 * 0.1;
  const Eigen::Matrix3d R_true = turn(track, 0, M_PI / 2.0, 1.05);
  AdaptiveNoiseScale gravity_scale, mag_scale;
  const auto fixes = exact_fixes(track, R_true, gravity_scale, mag_scale);
  auto considered = update_options<kRef>();
  for (int i = 0; i < 3; ++i) considered.considered[i] = true;
  Track learnt = track;
  const Covariance<Track::kState> P_before = track.P;
  // WHEN one copy is updated with them considered and one with them estimated
  ASSERT_EQ((iterated_stretch_update<6, kRef, 2, 0>(track, fixes, track.theta, {}, considered)),
            StretchUpdateResult::accepted);
  ASSERT_EQ((iterated_stretch_update<6, kRef, 2, 0>(learnt, fixes, learnt.theta, {}, update_options<kRef>())),
            StretchUpdateResult::accepted);
  // THEN the considered offsets keep their mean and their variance exactly (eq. 3.8)
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(track.ref[i], 0.0);
    EXPECT_NEAR(track.P(Track::kRefAt + i, Track::kRefAt + i), P_before(Track::kRefAt + i, Track::kRefAt + i),
                1e-15);
  }
  // AND their correlation with the gyro's parameters is kept, so that later updates still pay
  // for their uncertainty
  EXPECT_GT((track.P.block<6, 3>(3, Track::kRefAt).cwiseAbs().maxCoeff()), 0.0);
  // AND where they are estimated instead, the same fixes do teach them: their σ shrinks
  double smallest_ratio = 1.0;
  for (int i = 0; i < 3; ++i)
    smallest_ratio = std::min(smallest_ratio, learnt.P(Track::kRefAt + i, Track::kRefAt + i) /
                                                  P_before(Track::kRefAt + i, Track::kRefAt + i));
  EXPECT_LT(smallest_ratio, 0.99);
}

TEST(stretch_update, a_gravity_norm_fix_teaches_the_offset_along_gravity) {
  // GIVEN an accelerometer reading 0.2 m/s² high on z, level and at rest across a stretch,
  // with a gravity direction fix and the norm fix |f| = g
  constexpr int kRef = ReferenceErrorModel::kDiagonalParams;
  using Track = AttitudeTrack<6, kRef>;
  Track track = anchored_track<kRef>();
  for (int i = 0; i < 3; ++i) track.P(Track::kRefAt + i, Track::kRefAt + i) = 0.5 * 0.5;
  const Eigen::Vector3d reading = kGravityReading_mps2 + Eigen::Vector3d(0.0, 0.0, 0.2);
  track.gravity_nav.reading = reading;
  const std::vector<GyroTick> still(200, GyroTick{Eigen::Vector3d::Zero(), kStretchTick_s});
  track.append(still.data(), 200, 1e-8);
  AdaptiveNoiseScale scale;
  const std::array<DirectionFix, 1> fixes{
      DirectionFix{reading, &track.gravity_nav, ReferenceSensor::accel, kFixSigma_rad * kFixSigma_rad, &scale}};
  const double norm_sigma_mps2 = 2e-3;
  const std::array<NormFix, 1> norms{
      NormFix{reading, nullptr, ReferenceSensor::accel, 9.80665, norm_sigma_mps2 * norm_sigma_mps2}};
  // WHEN the track is updated
  ASSERT_EQ((iterated_stretch_update<6, kRef, 1, 1>(track, fixes, track.theta, norms, update_options<kRef>())),
            StretchUpdateResult::accepted);
  // THEN the z offset is 0.2 within 3σ, with σ near the norm fix's, and x, y keep their prior
  const double sigma_z = std::sqrt(track.P(Track::kRefAt + 2, Track::kRefAt + 2));
  EXPECT_LT(sigma_z, 2.0 * norm_sigma_mps2);
  EXPECT_NEAR(track.ref[2], 0.2, 3.0 * sigma_z);
  EXPECT_GT(std::sqrt(track.P(Track::kRefAt, Track::kRefAt)), 0.4);
}
