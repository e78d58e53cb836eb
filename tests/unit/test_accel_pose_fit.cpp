// The accelerometer's multi-position fit (docs/robust_filter.md §4.3, eq. 4.8).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "filter/accel_pose_fit.hpp"

using namespace imucal::filter;
using Model = ReferenceErrorModel;

namespace {

constexpr double kGravity_mps2 = 9.80665;

Model::Params true_errors(bool misalignment) {
  Model::Params r = Model::Params::Zero();
  r.segment<3>(Model::kAccelBiasAt) << 0.9, -1.3, 0.4;     // m/s²: beyond a 0.5 prior σ
  r.segment<3>(Model::kAccelScaleAt) << 0.07, -0.05, 0.03;  // 7 %: beyond a 3 % prior σ
  if (misalignment) r.segment<3>(Model::kAccelMisalignmentAt) << 0.004, -0.01, 0.02;
  return r;
}

Model::Params prior_sigma(bool misalignment) {
  Model::Params s = Model::Params::Zero();
  s.segment<3>(Model::kAccelBiasAt).setConstant(0.5);
  s.segment<3>(Model::kAccelScaleAt).setConstant(0.03);
  if (misalignment) s.segment<3>(Model::kAccelMisalignmentAt).setConstant(0.02);
  return s;
}

Eigen::Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

// one pose: the reading of gravity along `up`, averaged, with noise of σ per axis
Eigen::Vector3d reading(const Model::Params& r, const Eigen::Vector3d& up, double sigma,
                        std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, sigma);
  const Eigen::Vector3d f = kGravity_mps2 * up;
  return Model::accel_matrix(r) * f + Model::accel_bias_mps2(r) +
         Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
}

}  // namespace

TEST(accel_pose_fit, recovers_large_errors_from_many_poses_within_their_sigmas) {
  for (const bool misalignment : {false, true}) {
    // GIVEN 30 poses in random directions of an accelerometer off by up to 1.3 m/s² and 7 %,
    // each averaged to 2e-3 m/s² (so that, with the fit's floor, each |f| is known to ~3e-3)
    std::mt19937_64 rng(misalignment ? 7 : 3);
    const Model::Params truth = true_errors(misalignment);
    AccelPoseFit fit;
    fit.reset(Model::Params::Zero(), prior_sigma(misalignment), kGravity_mps2, 2e-3);
    const double sigma = 2e-3;
    for (int k = 0; k < 30; ++k) fit.add(reading(truth, random_direction(rng), sigma, rng), sigma * sigma);
    // THEN every estimated component is within 4σ of the truth, with a σ far below the prior's
    ASSERT_EQ(fit.poses(), 30u);
    for (int i = 0; i < Model::kParams; ++i) {
      if (!(prior_sigma(misalignment)[i] > 0.0)) {
        EXPECT_EQ(fit.estimate()[i], 0.0) << "held component " << i;
        EXPECT_EQ(fit.sigma(i), 0.0);
        continue;
      }
      EXPECT_LE(std::abs(fit.estimate()[i] - truth[i]), 4.0 * fit.sigma(i)) << "component " << i;
      EXPECT_LE(fit.sigma(i), 0.02 * prior_sigma(misalignment)[i]) << "component " << i;
    }
    // AND the residuals are of the size of the noise
    EXPECT_LT(fit.normalised_residual(), 3.0);
  }
}

TEST(accel_pose_fit, few_poses_keep_the_prior_sigma_where_they_cannot_separate) {
  // GIVEN three poses only, along the body axes (the paper's experiment)
  std::mt19937_64 rng(11);
  const Model::Params truth = true_errors(false);
  AccelPoseFit fit;
  fit.reset(Model::Params::Zero(), prior_sigma(false), kGravity_mps2, 2e-3);
  for (const Eigen::Vector3d up : {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitZ()})
    fit.add(reading(truth, up, 2e-3, rng), 4e-6);
  // THEN three norms cannot give six parameters: an axis's offset and scale stay uncertain
  // (σ of at least a fifth of the prior's), and the truth is within 3σ of the estimate
  for (int i = 0; i < 3; ++i) {
    const double bias_sigma = fit.sigma(Model::kAccelBiasAt + i);
    const double scale_sigma = fit.sigma(Model::kAccelScaleAt + i);
    EXPECT_GT(bias_sigma / 0.5 + scale_sigma / 0.03, 0.2) << "axis " << i;
    EXPECT_LE(std::abs(fit.estimate()[Model::kAccelBiasAt + i] - truth[Model::kAccelBiasAt + i]),
              3.0 * bias_sigma);
  }
}

TEST(accel_pose_fit, fixes_of_one_rest_make_one_pose) {
  // GIVEN ten fixes of one rest and then one of another
  std::mt19937_64 rng(5);
  const Model::Params truth = true_errors(false);
  AccelPoseFit fit;
  fit.reset(Model::Params::Zero(), prior_sigma(false), kGravity_mps2, 2e-3);
  const Eigen::Vector3d up = Eigen::Vector3d(0.2, 0.3, 0.9).normalized();
  for (int k = 0; k < 10; ++k) fit.add(reading(truth, up, 1e-3, rng), 1e-6);
  // THEN they count as one pose; a turned device starts the next
  EXPECT_EQ(fit.poses(), 1u);
  fit.add(reading(truth, Eigen::Vector3d::UnitX(), 1e-3, rng), 1e-6);
  EXPECT_EQ(fit.poses(), 2u);
}
