#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "math/so3.hpp"

using imucal::so3::exp;
using imucal::so3::log;
using imucal::so3::right_jacobian;
using Eigen::Matrix3d;
using Eigen::Vector3d;

TEST(so3, exp_matches_angle_axis) {
  const Vector3d phi(0.3, -1.2, 0.7);
  const Matrix3d expected = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
  EXPECT_LT((exp(phi) - expected).norm(), 1e-14);
}

TEST(so3, log_inverts_exp_over_the_whole_range) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    Vector3d axis(u(rng), u(rng), u(rng));
    axis.normalize();
    // angles from tiny to just below pi, where the series and the symmetric branch take over
    const double angle = (i % 4 == 0) ? 1e-9 * (i + 1) : (i % 4 == 1 ? 3.14159 : 3.1 * std::abs(u(rng)));
    const Vector3d phi = angle * axis;
    EXPECT_LT((log(exp(phi)) - phi).norm(), 1e-7) << "angle " << angle;
  }
}

TEST(so3, exp_of_small_vectors_is_orthonormal) {
  const Matrix3d r = exp(Vector3d(1e-12, -3e-12, 2e-12));
  EXPECT_LT((r.transpose() * r - Matrix3d::Identity()).norm(), 1e-15);
}

TEST(so3, right_jacobian_matches_finite_differences) {
  // Exp(phi + d) ≈ Exp(phi) Exp(Jr(phi) d)
  const Vector3d phi(0.4, 0.9, -0.5);
  const Matrix3d jr = right_jacobian(phi);
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    const Vector3d d = Vector3d::Unit(k) * h;
    const Vector3d numeric = log(exp(phi).transpose() * exp(phi + d)) / h;
    EXPECT_LT((numeric - jr.col(k)).norm(), 1e-6);
  }
}

TEST(so3, combined_exp_and_jacobian_equal_the_separate_ones) {
  for (const Vector3d& phi : {Vector3d(1e-6, 2e-6, -1e-6), Vector3d(0.4, 0.9, -0.5), Vector3d(2.0, -1.0, 1.5)}) {
    Matrix3d r, jr;
    imucal::so3::exp_and_right_jacobian(phi, r, jr);
    EXPECT_LT((r - exp(phi)).norm(), 1e-14);
    EXPECT_LT((jr - right_jacobian(phi)).norm(), 1e-14);
  }
}
