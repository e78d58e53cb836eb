// The reference sensors' own fits and their handover (docs/robust_filter.md §4.3, §5).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "filter/reference_error_fits.hpp"
#include "filter/robust_constants.hpp"

using namespace imucal::filter;
using Ref = ReferenceErrorModel;

namespace {

constexpr double kFitsGravity_mps2 = 9.80665;

ReferenceErrorFits configured(bool scale, bool mag) {
  ReferenceErrorFits fits;
  fits.configure({true, scale, false, mag}, kFitsGravity_mps2, 2e-3, 0.03, 60.0, 0.1);
  AccelCalibration accel;
  accel.bias_sigma_mps2.setConstant(0.5);
  accel.scale_sigma.setConstant(0.03);
  MagCalibration mag_prior;
  mag_prior.hard_iron_sigma_uT.setConstant(60.0);
  fits.reset(accel, mag_prior);
  return fits;
}

// the 6 faces of a cube, then the 8 corners: directions at least 35° apart
std::vector<Eigen::Vector3d> pose_directions() {
  std::vector<Eigen::Vector3d> up;
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {1.0, -1.0}) up.push_back(sign * Eigen::Vector3d::Unit(axis));
  for (double x : {1.0, -1.0})
    for (double y : {1.0, -1.0})
      for (double z : {1.0, -1.0}) up.push_back(Eigen::Vector3d(x, y, z).normalized());
  return up;
}

}  // namespace

TEST(reference_error_fits, the_accelerometer_hands_over_at_six_poses_for_scale_and_offset) {
  // GIVEN an accelerometer 0.3 m/s² and 2 % off, resting in the 6 face poses, each averaged to
  // 1e-3 m/s² (noise-free means: the test is of the rule, not of the noise)
  ReferenceErrorFits fits = configured(true, false);
  const Eigen::Vector3d bias(0.3, -0.2, 0.1);
  const Eigen::Vector3d scale(1.02, 0.99, 1.01);
  const std::vector<Eigen::Vector3d> up = pose_directions();
  // WHEN the poses arrive one by one
  int handed_at = -1;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d reading = scale.cwiseProduct(kFitsGravity_mps2 * up[k]) + bias;
    if (fits.observe_static_accel(reading, 1e-6, up[k]) == ReferenceErrorFits::PoseEvent::handed_over)
      handed_at = k + 1;
    // THEN until it hands over, the corrections use the fit's estimate, not the tracks' r
    if (!fits.accel_handed_over()) {
      const Ref::Params r = fits.correction_ref(Ref::Params::Zero());
      EXPECT_TRUE(r.segment<6>(Ref::kAccelBiasAt) == fits.accel_fit().estimate().segment<6>(Ref::kAccelBiasAt));
    }
  }
  // THEN it hands over exactly at the 6th pose, with the errors recovered within 3σ
  EXPECT_EQ(handed_at, robust::kPosesForAccelScale);
  EXPECT_EQ(fits.poses(), 6u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(fits.accel_fit().estimate()[Ref::kAccelBiasAt + i], bias[i],
                3.0 * fits.accel_fit().sigma(Ref::kAccelBiasAt + i));
    EXPECT_NEAR(fits.accel_fit().estimate()[Ref::kAccelScaleAt + i], scale[i] - 1.0,
                3.0 * fits.accel_fit().sigma(Ref::kAccelScaleAt + i));
  }
  // AND afterwards the corrections use the tracks' r
  Ref::Params tracks = Ref::Params::Constant(0.123);
  EXPECT_TRUE(fits.correction_ref(tracks) == tracks);
}

TEST(reference_error_fits, an_offset_model_on_a_scaled_accelerometer_finds_the_scale_and_estimates_it) {
  // GIVEN the offset model, and an accelerometer 0.2 m/s² and up to 2 % off, resting in the 6
  // face poses and the 8 corners
  ReferenceErrorFits fits = configured(false, false);
  const Eigen::Vector3d bias(0.2, -0.1, 0.15);
  const Eigen::Vector3d scale(1.02, 0.99, 1.015);
  int found_at = -1, handed_at = -1;
  const std::vector<Eigen::Vector3d> up = pose_directions();
  for (std::size_t k = 0; k < up.size(); ++k) {
    const auto event = fits.observe_static_accel(scale.cwiseProduct(kFitsGravity_mps2 * up[k]) + bias, 1e-6, up[k]);
    if (event == ReferenceErrorFits::PoseEvent::scale_found) found_at = static_cast<int>(k) + 1;
    if (event == ReferenceErrorFits::PoseEvent::handed_over) handed_at = static_cast<int>(k) + 1;
  }
  // THEN the offsets alone do not fit the first 4 poses (eq. 4.10): the scale is estimated
  // from there on, never handed over before that
  EXPECT_EQ(found_at, robust::kPosesForAccelBias);
  EXPECT_TRUE(fits.accel_scale_found());
  EXPECT_TRUE(fits.estimates_accel_scale());
  // AND it hands over once 6 poses fit offsets and scales, with both within 3σ
  EXPECT_GE(handed_at, robust::kPosesForAccelScale);
  ASSERT_TRUE(fits.accel_handed_over());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(fits.accel_fit().estimate()[Ref::kAccelBiasAt + i], bias[i],
                3.0 * fits.accel_fit().sigma(Ref::kAccelBiasAt + i));
    EXPECT_NEAR(fits.accel_fit().estimate()[Ref::kAccelScaleAt + i], scale[i] - 1.0,
                3.0 * fits.accel_fit().sigma(Ref::kAccelScaleAt + i));
  }
}

TEST(reference_error_fits, poses_closer_than_30_degrees_count_once) {
  // GIVEN the same face offered again, slightly tilted (10°)
  ReferenceErrorFits fits = configured(true, false);
  const Eigen::Vector3d up(0.0, 0.0, 1.0);
  const Eigen::Vector3d tilted = Eigen::Vector3d(std::sin(0.17), 0.0, std::cos(0.17));
  fits.observe_static_accel(kFitsGravity_mps2 * up, 1e-6, up);
  fits.observe_static_accel(kFitsGravity_mps2 * tilted, 1e-6, tilted);
  // THEN the pose count is 1, and no handover happens however many times it repeats
  for (int k = 0; k < 20; ++k)
    EXPECT_EQ(fits.observe_static_accel(kFitsGravity_mps2 * up, 1e-6, up), ReferenceErrorFits::PoseEvent::none);
  EXPECT_EQ(fits.poses(), 1u);
  EXPECT_FALSE(fits.accel_handed_over());
}

TEST(reference_error_fits, a_prior_that_knows_the_accelerometer_is_handed_over_at_once) {
  // GIVEN a loaded state whose accelerometer is known to 1e-3 m/s² and 1e-4
  ReferenceErrorFits fits;
  fits.configure({true, true, false, false}, kFitsGravity_mps2, 2e-3, 0.03, 60.0, 0.1);
  AccelCalibration accel;
  accel.bias_sigma_mps2.setConstant(1e-3);
  accel.scale_sigma.setConstant(1e-4);
  fits.reset(accel, MagCalibration{});
  // THEN it needs no poses first
  EXPECT_TRUE(fits.accel_handed_over());
}

TEST(reference_error_fits, the_sphere_fit_takes_only_readings_that_have_moved_on) {
  // GIVEN the fit, a resting field reading repeated for 10 s at 100 Hz
  ReferenceErrorFits fits = configured(false, true);
  const Eigen::Vector3d field(25.0, 0.0, -43.3);
  for (int k = 0; k < 1000; ++k) fits.observe_field(field, 0.01 * k, 0.04);
  // THEN it took one: a resting device would otherwise fit a tiny sphere to its own noise
  EXPECT_EQ(fits.fit_readings(), 1);
  EXPECT_FALSE(fits.hard_iron_handed_over());
}

TEST(reference_error_fits, the_hard_iron_hands_over_once_known_to_1_percent_of_the_field) {
  // GIVEN a field of 50 µT with 40 µT of hard iron, read while the device turns through every
  // direction (a reading every 0.1 s, each 0.2 µT noisy)
  ReferenceErrorFits fits = configured(false, true);
  const Eigen::Vector3d hard_iron(40.0, -25.0, 10.0);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  bool handed = false;
  int readings = 0;
  for (; readings < 2000 && !handed; ++readings) {
    const Eigen::Vector3d direction = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Vector3d noise = 0.2 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    handed = fits.observe_field(50.0 * direction + hard_iron + noise, 0.1 * readings, 0.04) ==
             ReferenceErrorFits::FieldEvent::handed_over;
  }
  // THEN it hands over, after at least 50 readings, with σ ≤ 1 % of the field and the hard
  // iron within 3σ on every axis
  ASSERT_TRUE(handed);
  EXPECT_GE(fits.fit_readings(), robust::kHardIronHandoverSamples);
  const Eigen::Matrix3d cov = fits.handed_hard_iron_covariance_uT2();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::sqrt(cov(i, i)), 0.01 * fits.fit_field_uT());
    EXPECT_NEAR(fits.handed_hard_iron_uT()[i], hard_iron[i], 3.0 * std::sqrt(cov(i, i)));
  }
  // AND the readings that follow, on the same sphere, never make its judge find soft iron
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d direction = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Vector3d noise = 0.2 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    EXPECT_EQ(fits.observe_field(50.0 * direction + hard_iron + noise, 0.1 * (readings + k), 0.04),
              ReferenceErrorFits::FieldEvent::none);
  }
  EXPECT_TRUE(fits.hard_iron_handed_over());
  EXPECT_FALSE(fits.soft_iron_found());
}

TEST(reference_error_fits, a_hard_iron_model_on_an_ellipsoid_finds_the_soft_iron_and_estimates_it) {
  // GIVEN the hard-iron model, and a field of 50 µT seen through 4 % of soft iron and 30 µT
  // of hard iron, read while the device turns through every direction
  ReferenceErrorFits fits = configured(false, true);
  Eigen::Matrix3d soft_iron;
  soft_iron << 1.04, 0.02, -0.01, 0.02, 0.97, 0.03, -0.01, 0.03, 1.0;
  const Eigen::Vector3d hard_iron(30.0, -10.0, 20.0);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> normal;
  int found_at = -1, handed_at = -1;
  for (int k = 0; k < 3000 && handed_at < 0; ++k) {
    const Eigen::Vector3d direction = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Vector3d noise = 0.2 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    const auto event = fits.observe_field(soft_iron * (50.0 * direction) + hard_iron + noise, 0.1 * k, 0.04);
    if (event == ReferenceErrorFits::FieldEvent::soft_iron_found) found_at = k;
    if (event == ReferenceErrorFits::FieldEvent::handed_over) handed_at = k;
  }
  // THEN its judge finds the soft iron before anything is handed over, and from then on the
  // soft iron is estimated
  ASSERT_GE(found_at, 0);
  EXPECT_TRUE(fits.soft_iron_found());
  EXPECT_TRUE(fits.estimates_soft_iron());
  // AND the ellipsoid hands over later, with Sm (determinant 1) and h within 3σ
  ASSERT_GT(handed_at, found_at);
  const Eigen::Matrix3d normalised = soft_iron / std::cbrt(soft_iron.determinant());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(fits.soft_iron()(r, c), normalised(r, c), 3.0 * fits.soft_iron_sigma()(r, c)) << r << c;
  const Eigen::Matrix3d cov = fits.fit_hard_iron_covariance_uT2();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(fits.fit_hard_iron_uT()[i], hard_iron[i], 3.0 * std::sqrt(cov(i, i)));
  // AND a reset to the prior estimates the hard iron alone again, as configured
  fits.reset(AccelCalibration{}, MagCalibration{});
  EXPECT_FALSE(fits.estimates_soft_iron());
  EXPECT_FALSE(fits.soft_iron_found());
}

TEST(reference_error_fits, a_prior_saved_after_the_scale_and_soft_iron_were_found_brings_them) {
  // GIVEN the offset and hard-iron models, and a loaded state whose fits had found the
  // accelerometer's scale factors and the soft iron, both known well
  ReferenceErrorFits fits;
  fits.configure({true, false, false, true, false}, kFitsGravity_mps2, 2e-3, 0.03, 60.0, 0.1);
  AccelCalibration accel;
  accel.matrix.diagonal() << 1.02, 0.99, 1.015;
  accel.bias_sigma_mps2.setConstant(1e-3);
  accel.scale_sigma.setConstant(1e-4);
  MagCalibration mag;
  mag.soft_iron << 1.05, 0.02, 0.0, 0.02, 0.97, 0.01, 0.0, 0.01, 0.98;
  mag.soft_iron_sigma.setConstant(1e-3);
  mag.hard_iron_sigma_uT.setConstant(0.1);
  mag.field_uT = 50.0;
  // WHEN reset from it
  fits.reset(accel, mag, {.accel_scale = true, .soft_iron = true});
  // THEN both are estimated from the start, count as found, and are handed over at once with
  // the saved values
  EXPECT_TRUE(fits.estimates_accel_scale());
  EXPECT_TRUE(fits.accel_scale_found());
  EXPECT_TRUE(fits.estimates_soft_iron());
  EXPECT_TRUE(fits.soft_iron_found());
  EXPECT_TRUE(fits.accel_handed_over());
  EXPECT_TRUE(fits.hard_iron_handed_over());
  EXPECT_TRUE(fits.soft_iron() == mag.soft_iron);
  // AND a reset from a prior without them goes back to the configured models
  fits.reset(AccelCalibration{}, MagCalibration{});
  EXPECT_FALSE(fits.estimates_accel_scale());
  EXPECT_FALSE(fits.estimates_soft_iron());
  EXPECT_FALSE(fits.accel_scale_found());
}
