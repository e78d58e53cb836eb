#include "reference/quasi_static_detector.hpp"

#include <algorithm>
#include <cmath>

#include "core/units.hpp"

namespace imucal::reference {

double SensorBlockStats::variance_sum() const {
  if (count < 2) return 0.0;
  const Eigen::Vector3d m = sum / count;
  const Eigen::Vector3d var = (sum_sq - count * m.cwiseProduct(m)) / (count - 1);
  return var.cwiseMax(0.0).sum();
}

double QuasiStaticDetector::noise_var(const NoiseEstimate& n) {
  if (n.fixed_var > 0.0) return n.fixed_var;
  if (n.confirmed >= static_cast<std::uint64_t>(kBootstrapBlocks))
    return n.confirmed_var_sum / static_cast<double>(n.confirmed);
  // The smallest of many block variances underestimates σ²; twice it is a usable start.
  return n.has_min ? std::max(2.0 * n.min_block_var, 1e-12) : 1e-12;
}

void QuasiStaticDetector::observe_block(NoiseEstimate& n, const SensorBlockStats& s) {
  if (s.count < 3) return;
  const double per_axis = s.variance_sum() / 3.0;
  if (!n.has_min || per_axis < n.min_block_var) {
    n.min_block_var = per_axis;
    n.has_min = true;
    refresh(n);
  }
}

void QuasiStaticDetector::observe(const BlockStatistics& block) {
  observe_block(gyro_, block.gyro);
  observe_block(accel_, block.accel);
  observe_block(mag_, block.mag);
}

void QuasiStaticDetector::set_known_noise(double gyro_radps, double accel_mps2, double mag_uT) {
  gyro_.fixed_var = gyro_radps * gyro_radps;
  accel_.fixed_var = accel_mps2 * accel_mps2;
  mag_.fixed_var = mag_uT * mag_uT;
  for (NoiseEstimate* n : {&gyro_, &accel_, &mag_}) refresh(*n);
}

bool QuasiStaticDetector::is_candidate(const BlockStatistics& block,
                                       const Eigen::Vector3d& calibrated_mean_radps,
                                       double offset_sigma_radps,
                                       double specific_force_norm_mps2, double gravity_mps2,
                                       double gravity_slack_mps2) const {
  if (block.gyro.count < 3 || block.accel.count < 3) return false;
  const double gyro_var = gyro_noise_var_radps2();
  const double accel_var = accel_noise_var_mps4();
  if (block.gyro.variance_sum() > kSpreadFactor * 3.0 * gyro_var) return false;
  if (block.accel.variance_sum() > kSpreadFactor * 3.0 * accel_var) return false;

  const double rate_limit = kMeanSigmas * std::sqrt(gyro_var / block.gyro.count) +
                            3.0 * offset_sigma_radps;
  if (calibrated_mean_radps.norm() > rate_limit) return false;

  const Eigen::Vector3d accel_mean = block.accel.mean();
  if (std::abs(specific_force_norm_mps2 - gravity_mps2) >
      kGravityTolerance_mps2 + gravity_slack_mps2)
    return false;

  // consistency with the open interval (catches slow rotations)
  if (interval_.accel.count > 0) {
    const double n = block.accel.count;
    const double limit = kMeanSigmas * std::sqrt(accel_var * (1.0 / n + 1.0 / interval_.accel.count));
    if ((accel_mean - interval_.accel.mean()).norm() > limit * std::sqrt(3.0)) return false;
  }
  if (interval_.mag.count > 0 && block.mag.count > 0) {
    const double mag_var = mag_noise_var_uT2();
    const double n = block.mag.count;
    const double limit = kMeanSigmas * std::sqrt(mag_var * (1.0 / n + 1.0 / interval_.mag.count));
    if ((block.mag.mean() - interval_.mag.mean()).norm() > limit * std::sqrt(3.0)) return false;
  }
  return true;
}

void QuasiStaticDetector::confirm_static(const BlockStatistics& block) {
  auto learn = [](NoiseEstimate& n, const SensorBlockStats& s) {
    if (s.count < 3) return;
    n.confirmed_var_sum += s.variance_sum() / 3.0;
    ++n.confirmed;
    refresh(n);
  };
  learn(gyro_, block.gyro);
  learn(accel_, block.accel);
  learn(mag_, block.mag);
  interval_.accel.sum += block.accel.sum;
  interval_.accel.sum_sq += block.accel.sum_sq;
  interval_.accel.count += block.accel.count;
  interval_.mag.sum += block.mag.sum;
  interval_.mag.sum_sq += block.mag.sum_sq;
  interval_.mag.count += block.mag.count;
}

}  // namespace imucal::reference
