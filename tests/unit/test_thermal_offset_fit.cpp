// The gyro offset's thermal slope, learnt from rests (docs/robust_filter.md §6.1).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "filter/robust_constants.hpp"
#include "filter/thermal_offset_fit.hpp"

using imucal::filter::ThermalOffsetFit;

namespace {

constexpr double kPriorSlopeSigma = 1e-3;  // rad/s/°C
constexpr double kRestNoiseVar = 1e-8;     // (1e-4 rad/s)²: a rest's mean from the white noise

ThermalOffsetFit fit_from(double reference_degC, double walk_radps_per_sqrt_s = 0.0) {
  ThermalOffsetFit fit;
  ThermalOffsetFit::Prior prior;
  prior.reference_degC = reference_degC;
  prior.slope_sigma_radps_per_degC.setConstant(kPriorSlopeSigma);
  prior.offset_walk_radps_per_sqrt_s = walk_radps_per_sqrt_s;
  fit.reset(prior);
  return fit;
}

// the σ of one rest's mean as the fit takes it: the white noise's and the Earth's rate
double rest_sigma_radps() {
  using imucal::filter::robust::kEarthRate_radps;
  return std::sqrt(kRestNoiseVar + kEarthRate_radps * kEarthRate_radps);
}

}  // namespace

TEST(thermal_offset_fit, rests_over_a_warm_up_give_the_slope_within_its_sigma) {
  // GIVEN an offset of (0.01, −0.02, 0.005) + k·(T − 20) with k = (3e-4, −2e-4, 5e-4) rad/s/°C,
  // seen at 30 rests from 20 to 45 °C with the noise the fit assumes
  const Eigen::Vector3d offset(0.01, -0.02, 0.005), slope(3e-4, -2e-4, 5e-4);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, rest_sigma_radps());
  ThermalOffsetFit fit = fit_from(20.0);
  // WHEN they are fed in turn
  for (int i = 0; i < 30; ++i) {
    const double t_degC = 20.0 + 25.0 * i / 29.0;
    const Eigen::Vector3d mean = offset + slope * (t_degC - 20.0) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    fit.add_rest(mean, kRestNoiseVar, t_degC, 10.0 * i);
  }
  // THEN the slope is within 3σ of the truth, its σ is a straight line's through 30 points
  // spread evenly over 25 °C (σ/(√30·7.46 °C) ≈ 3.0e-6, 7.46 °C their spread), and every axis
  // is observable
  const Eigen::Vector3d sigma = fit.slope_sigma_radps_per_degC();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(fit.slope_radps_per_degC()[i] - slope[i]), 3.0 * sigma[i]) << "axis " << i;
    EXPECT_NEAR(sigma[i], rest_sigma_radps() / (std::sqrt(30.0) * 7.462), 0.05e-6) << "axis " << i;
    EXPECT_TRUE(fit.observable(0.25)[i]);
  }
  EXPECT_EQ(fit.rests(), 30);
  EXPECT_DOUBLE_EQ(fit.rest_min_degC(), 20.0);
  EXPECT_DOUBLE_EQ(fit.rest_max_degC(), 45.0);
}

TEST(thermal_offset_fit, rests_at_one_temperature_leave_the_slope_at_its_prior) {
  // GIVEN rests that all lie at 25 °C, 5 °C from the reference
  ThermalOffsetFit fit = fit_from(20.0);
  for (int i = 0; i < 20; ++i) fit.add_rest(Eigen::Vector3d(0.01, 0.0, -0.01), kRestNoiseVar, 25.0, i);
  // THEN the offset there is known, but not how it changes: c and k are traded against each
  // other along one line, and the slope's σ stays near its prior's
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(fit.slope_sigma_radps_per_degC()[i], 0.9 * kPriorSlopeSigma);
    EXPECT_FALSE(fit.observable(0.25)[i]);
  }
}

TEST(thermal_offset_fit, a_walking_offset_is_not_mistaken_for_a_confident_slope) {
  // GIVEN an offset that only walks (2e-5 rad/s/√s, the rate configured), rests every 10 s
  // for an hour while the sensor warms steadily from 20 to 40 °C — the walk and the warming
  // both grow with time — over 40 sensors
  const double walk = 2e-5;
  double sum_z2 = 0.0;
  int n = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> unit(0.0, 1.0);
    ThermalOffsetFit fit = fit_from(20.0, walk);
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    for (int i = 0; i < 360; ++i) {
      if (i > 0) offset += walk * std::sqrt(10.0) * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
      const Eigen::Vector3d seen =
          offset + rest_sigma_radps() * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
      fit.add_rest(seen, kRestNoiseVar, 20.0 + 20.0 * i / 359.0, 10.0 * i);
    }
    for (int i = 0; i < 3; ++i) {
      sum_z2 += std::pow(fit.slope_radps_per_degC()[i] / fit.slope_sigma_radps_per_degC()[i], 2);
      ++n;
    }
  }
  // THEN the slope found is zero within its σ: RMS(error/σ) near 1 (120 draws: within
  // [0.75, 1.25] but for a chance of about 1e-3)
  const double rms = std::sqrt(sum_z2 / n);
  EXPECT_GE(rms, 0.75);
  EXPECT_LE(rms, 1.25);
}
