// The reference sensors' error model and the hard-iron sphere fit (docs/robust_filter.md §4–5).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "filter/hard_iron_sphere_fit.hpp"
#include "filter/reference_error_model.hpp"
#include "imucal/filter/static_pose_set.hpp"

using namespace imucal::filter;
using Model = ReferenceErrorModel;

namespace {

Model::Params some_errors() {
  Model::Params r;
  r << 0.3, -0.2, 0.1, 0.02, -0.01, 0.03, 40.0, -25.0, 10.0, 0.004, -0.009, 0.015;
  return r;
}

// central differences of a function of r
template <typename F>
Model::Jacobian numeric_jacobian(const F& f, const Model::Params& r) {
  Model::Jacobian j;
  for (int k = 0; k < Model::kParams; ++k) {
    Model::Params plus = r, minus = r;
    const double step = 1e-6;
    plus[k] += step;
    minus[k] -= step;
    j.col(k) = (f(plus) - f(minus)) / (2.0 * step);
  }
  return j;
}

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::Vector3d v(normal(rng), normal(rng), normal(rng));
  return v.normalized();
}

}  // namespace

TEST(reference_error_model, corrections_invert_the_sensor_models) {
  // GIVEN errors r and a true specific force and field
  const Model::Params r = some_errors();
  const Eigen::Vector3d f(1.0, -2.0, 9.5);
  const Eigen::Vector3d m(20.0, 5.0, -40.0);
  // WHEN the sensors read them through eq. 4.1 and 4.2's forward models
  const Eigen::Vector3d accel = Model::accel_matrix(r) * f + Model::accel_bias_mps2(r);
  const Eigen::Vector3d mag = m + Model::hard_iron_uT(r);
  // THEN the corrections give them back
  EXPECT_LE((Model::specific_force(r, accel) - f).norm(), 1e-12);
  EXPECT_LE((Model::field(r, mag) - m).norm(), 1e-12);
}

TEST(reference_error_model, accelerometer_matrix_is_upper_triangular) {
  // GIVEN errors with misalignment (eq. 4.6)
  const Model::Params r = some_errors();
  // WHEN the matrix is formed
  const Eigen::Matrix3d sa = Model::accel_matrix(r);
  // THEN the misalignment sits above the diagonal, in the documented order, and nothing below
  EXPECT_DOUBLE_EQ(sa(0, 1), r[Model::kAccelMisalignmentAt + 0]);
  EXPECT_DOUBLE_EQ(sa(0, 2), r[Model::kAccelMisalignmentAt + 1]);
  EXPECT_DOUBLE_EQ(sa(1, 2), r[Model::kAccelMisalignmentAt + 2]);
  EXPECT_EQ(sa(1, 0), 0.0);
  EXPECT_EQ(sa(2, 0), 0.0);
  EXPECT_EQ(sa(2, 1), 0.0);
  EXPECT_DOUBLE_EQ(sa(1, 1), 1.0 + r[Model::kAccelScaleAt + 1]);
}

TEST(reference_error_model, jacobians_match_central_differences) {
  // GIVEN errors r and readings
  const Model::Params r = some_errors();
  const Eigen::Vector3d accel(0.5, -1.0, 9.9);
  const Eigen::Vector3d mag(25.0, -3.0, 44.0);
  // WHEN the analytic Jacobians are compared with numeric ones
  const auto force = [&](const Model::Params& p) { return Model::specific_force(p, accel); };
  const auto field = [&](const Model::Params& p) { return Model::field(p, mag); };
  const auto direction = [&](const Model::Params& p) {
    return Eigen::Vector3d(Model::specific_force(p, accel).normalized());
  };
  // THEN they agree to the differences' truncation error
  EXPECT_LE((Model::specific_force_jacobian(r, accel) - numeric_jacobian(force, r)).norm(), 1e-8);
  EXPECT_LE((Model::field_jacobian() - numeric_jacobian(field, r)).norm(), 1e-8);
  const Model::Jacobian analytic = Model::direction_jacobian(
      Model::specific_force(r, accel), Model::specific_force_jacobian(r, accel));
  EXPECT_LE((analytic - numeric_jacobian(direction, r)).norm(), 1e-8);
}

TEST(hard_iron_sphere_fit, recovers_the_offset_within_its_sigma) {
  // GIVEN readings of a 50 µT field in random directions, offset by h, with 0.2 µT noise
  const Eigen::Vector3d h(35.0, -52.0, 18.0);
  const double noise_uT = 0.2;
  double sum_z2 = 0.0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    HardIronSphereFit fit(60.0);
    // WHEN 400 readings are fitted
    for (int i = 0; i < 400; ++i) {
      const Eigen::Vector3d noise(normal(rng), normal(rng), normal(rng));
      fit.add(50.0 * random_unit(rng) + h + noise_uT * noise, noise_uT * noise_uT);
    }
    // THEN the offset is within 4σ and the errors are of the size σ says
    const Eigen::Matrix3d cov = fit.hard_iron_covariance_uT2();
    for (int i = 0; i < 3; ++i) {
      const double z = (fit.hard_iron_uT()[i] - h[i]) / std::sqrt(cov(i, i));
      EXPECT_LE(std::abs(z), 4.0) << "seed " << seed << " axis " << i;
      sum_z2 += z * z;
      ++n;
    }
    EXPECT_NEAR(fit.field_uT(), 50.0, 0.1);
  }
  const double rms = std::sqrt(sum_z2 / n);
  EXPECT_GE(rms, 0.5);
  EXPECT_LE(rms, 2.0);
}

TEST(hard_iron_sphere_fit, readings_along_one_circle_leave_the_normal_unknown) {
  // GIVEN readings of a field turning only about z (a circle of the sphere)
  const Eigen::Vector3d h(10.0, 20.0, -30.0);
  HardIronSphereFit fit(60.0);
  for (int i = 0; i < 360; ++i) {
    const double a = i * 3.14159265358979 / 180.0;
    fit.add(Eigen::Vector3d(40.0 * std::cos(a), 40.0 * std::sin(a), -30.0) + h, 0.04);
  }
  // THEN x and y are known, while z stays close to its prior σ
  const Eigen::Matrix3d cov = fit.hard_iron_covariance_uT2();
  EXPECT_LE(std::sqrt(cov(0, 0)), 0.1);
  EXPECT_LE(std::sqrt(cov(1, 1)), 0.1);
  EXPECT_GE(std::sqrt(cov(2, 2)), 10.0);
}

TEST(static_pose_set, counts_directions_at_least_30_degrees_apart) {
  // GIVEN an empty set
  StaticPoseSet poses;
  // WHEN the same face is seen twice, then one 20° away, then one 40° away
  const double deg = 3.14159265358979 / 180.0;
  poses.observe(Eigen::Vector3d::UnitZ());
  poses.observe(Eigen::Vector3d::UnitZ());
  poses.observe(Eigen::Vector3d(std::sin(20 * deg), 0.0, std::cos(20 * deg)));
  poses.observe(Eigen::Vector3d(std::sin(40 * deg), 0.0, std::cos(40 * deg)));
  // THEN two poses are counted
  EXPECT_EQ(poses.count(), 2u);
  // AND the six faces of a cube count six
  StaticPoseSet faces;
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {1.0, -1.0}) faces.observe(sign * Eigen::Vector3d::Unit(axis));
  EXPECT_EQ(faces.count(), 6u);
}
