#include <gtest/gtest.h>

#include <random>

#include "filter/gyro_preintegration.hpp"

using namespace imucal::filter;
using Eigen::Vector3d;

namespace {

template <int kParams>
GyroPreintegration<kParams> integrate(const typename GyroErrorModel<kParams>::Params& theta,
                                      const std::vector<Vector3d>& gyro, double dt) {
  GyroPreintegration<kParams> pre;
  for (const auto& m : gyro) pre.integrate(theta, m, dt, 0.0);
  return pre;
}

std::vector<Vector3d> tumbling_gyro(int n) {
  std::vector<Vector3d> out;
  for (int k = 0; k < n; ++k) {
    const double t = k * 0.005;
    out.emplace_back(1.5 * std::sin(1.1 * t), -0.8 + std::cos(0.7 * t), 2.0 * std::sin(0.3 * t + 1.0));
  }
  return out;
}

template <int kParams>
void expect_jacobian_matches_finite_differences(typename GyroErrorModel<kParams>::Params theta) {
  const auto gyro = tumbling_gyro(400);  // 2 s, several rad about every axis
  const auto pre = integrate<kParams>(theta, gyro, 0.005);
  const double h = 1e-7;
  for (int p = 0; p < kParams; ++p) {
    auto shifted = theta;
    shifted[p] += h;
    const auto moved = integrate<kParams>(shifted, gyro, 0.005);
    // ΔR(θ + δ) ≈ ΔR(θ) Exp(J δ)
    const Vector3d numeric = imucal::so3::log(pre.delta_R.transpose() * moved.delta_R) / h;
    EXPECT_LT((numeric - pre.jacobian().col(p)).norm(), 2e-5 * (1.0 + numeric.norm()))
        << "parameter " << p;
  }
}

}  // namespace

TEST(gyro_preintegration, scale_bias_jacobian_matches_finite_differences) {
  GyroErrorModel<6>::Params theta;
  theta << 0.95, 1.05, 0.9, 0.02, -0.03, 0.01;
  expect_jacobian_matches_finite_differences<6>(theta);
}

TEST(gyro_preintegration, full_jacobian_matches_finite_differences) {
  GyroErrorModel<12>::Params theta;
  theta << 0.95, 0.01, -0.02, 0.015, 1.05, 0.005, -0.01, 0.02, 0.9, 0.02, -0.03, 0.01;
  expect_jacobian_matches_finite_differences<12>(theta);
}

TEST(gyro_error_model, bilinear_rate_and_its_jacobian) {
  using Model = GyroErrorModel<6>;
  Model::Params theta;
  theta << 0.9, 1.1, 1.0, 0.1, -0.2, 0.3;
  const Vector3d m(1.0, 2.0, -1.0);
  // ω = W (m − b)
  const Vector3d expected(0.9 * 0.9, 1.1 * 2.2, 1.0 * -1.3);
  EXPECT_LT((Model::rate(theta, m) - expected).norm(), 1e-14);
  const auto d = Model::rate_jacobian(theta, m);
  for (int p = 0; p < 6; ++p) {
    auto shifted = theta;
    shifted[p] += 1e-7;
    const Vector3d numeric = (Model::rate(shifted, m) - Model::rate(theta, m)) / 1e-7;
    EXPECT_LT((numeric - d.col(p)).norm(), 1e-6);
  }
}
