// The hard and soft iron from the field's strength (docs/robust_filter.md §5.1, eq. 5.6).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "filter/soft_iron_ellipsoid_fit.hpp"

using namespace imucal::filter;

namespace {

// a symmetric soft iron with entries up to ~12 %, normalised to determinant 1
Eigen::Matrix3d soft_iron_truth() {
  Eigen::Matrix3d sm;
  sm << 1.10, 0.05, -0.08, 0.05, 0.93, 0.04, -0.08, 0.04, 1.02;
  return sm / std::cbrt(sm.determinant());
}

void expect_within(const SoftIronEllipsoidFit& fit, const Eigen::Vector3d& h, const Eigen::Matrix3d& sm,
                   double sigmas) {
  const Eigen::Matrix3d cov = fit.hard_iron_covariance_uT2();
  const Eigen::Matrix3d sm_sigma = fit.soft_iron_sigma();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(fit.hard_iron_uT()[i], h[i], sigmas * std::sqrt(cov(i, i))) << "axis " << i;
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(fit.soft_iron()(i, j), sm(i, j), sigmas * sm_sigma(i, j)) << i << j;
  }
}

}  // namespace

TEST(soft_iron_ellipsoid_fit, recovers_hard_and_soft_iron_from_readings_in_every_direction) {
  // GIVEN readings of a 50 µT field in 400 random directions through Sm and h, 0.2 µT noise
  const Eigen::Matrix3d sm = soft_iron_truth();
  const Eigen::Vector3d h(35.0, -52.0, 18.0);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  SoftIronEllipsoidFit fit;
  fit.reset(60.0, 0.1);
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3d m = 50.0 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Vector3d noise(normal(rng), normal(rng), normal(rng));
    fit.add(sm * m + h + 0.2 * noise, 0.04, 0.0);
  }
  // THEN h and Sm are within 3σ, σ(h) is below 1 % of the field, and the field is 50 µT
  expect_within(fit, h, sm, 3.0);
  EXPECT_LT(std::sqrt(fit.hard_iron_covariance_uT2().diagonal().maxCoeff()), 0.5);
  EXPECT_NEAR(fit.field_uT(), 50.0, 0.1);
  // AND the readings fit the ellipsoid: their normalised residual is about 1
  EXPECT_NEAR(fit.normalised_residual(), 1.0, 0.2);
}

TEST(soft_iron_ellipsoid_fit, three_circles_about_the_body_axes_are_enough) {
  // GIVEN the paper's motion: the field turned about x, then y, then z, one circle each
  const Eigen::Matrix3d sm = soft_iron_truth();
  const Eigen::Vector3d h(20.0, -30.0, 10.0);
  const Eigen::Vector3d earth(25.0, 0.0, -43.3);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  SoftIronEllipsoidFit fit;
  fit.reset(60.0, 0.1);
  for (int axis = 0; axis < 3; ++axis)
    for (int k = 0; k < 80; ++k) {
      const Eigen::Matrix3d turn = Eigen::AngleAxisd(k * M_PI / 40.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
      const Eigen::Vector3d noise(normal(rng), normal(rng), normal(rng));
      fit.add(sm * (turn.transpose() * earth) + h + 0.2 * noise, 0.04, 0.0);
    }
  // THEN the fit has not settled in another basin: h and Sm are within 3σ of the truth
  expect_within(fit, h, sm, 3.0);
  EXPECT_LT(std::sqrt(fit.hard_iron_covariance_uT2().diagonal().maxCoeff()), 0.5);
}

TEST(soft_iron_ellipsoid_fit, a_field_disturbed_throughout_widens_its_sigma) {
  // GIVEN 320 readings whose strength wanders by ±5 µT (a field disturbed all along)
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  SoftIronEllipsoidFit fit;
  fit.reset(60.0, 0.1);
  for (int k = 0; k < 320; ++k) {
    const double strength = 50.0 + 5.0 * normal(rng);
    fit.add(strength * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized(), 0.04, 0.0);
  }
  // THEN the residual says the model does not hold (it blocks the handover, eq. 5.4), and the
  // σ carry that misfit: the hard iron (zero here) is within 3σ on every axis
  EXPECT_GT(fit.normalised_residual(), 100.0);
  EXPECT_GT(fit.misfit_scale(), 100.0);
  const Eigen::Matrix3d cov = fit.hard_iron_covariance_uT2();
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(fit.hard_iron_uT()[i]), 3.0 * std::sqrt(cov(i, i))) << "axis " << i;
}
