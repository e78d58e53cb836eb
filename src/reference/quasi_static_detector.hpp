// Quasi-static detection over short blocks of ticks, with thresholds derived from the noise
// measured in the data rather than fixed constants (docs/robust_filter.md §6).
//
// A block is a static candidate when, all at once:
//   - the spread of gyro and accelerometer samples within the block is consistent with their
//     white noise (sum over axes of the sample variances < kSpreadFactor · 3 · σ²);
//   - the calibrated mean rate is zero within the noise of the block mean and the uncertainty
//     of the current offset estimate;
//   - the mean specific force and field agree with the interval that is open so far (a slow
//     rotation shows up here even when each block looks still);
//   - the specific force's norm (the accelerometer corrected by its estimated errors) is within
//     kGravityTolerance_mps2 of gravity, widened by the uncertainty of those errors.
// The noise σ² of each sensor is the mean within-block variance over confirmed static blocks;
// until enough of them are seen it is bootstrapped from the smallest block variance so far.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace imucal::reference {

struct SensorBlockStats {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  int count = 0;

  void add(const Eigen::Vector3d& v) {
    sum += v;
    sum_sq += v.cwiseProduct(v);
    ++count;
  }
  Eigen::Vector3d mean() const { return count ? Eigen::Vector3d(sum / count) : Eigen::Vector3d::Zero(); }
  // sum over axes of the unbiased per-axis sample variance
  double variance_sum() const;
};

struct BlockStatistics {
  SensorBlockStats gyro;   // rad/s, raw
  SensorBlockStats accel;  // m/s²
  SensorBlockStats mag;    // µT
  double duration_s = 0.0;
};

class QuasiStaticDetector {
 public:
  static constexpr double kSpreadFactor = 2.5;
  static constexpr double kMeanSigmas = 4.0;
  static constexpr double kGravityTolerance_mps2 = 0.5;
  static constexpr int kBootstrapBlocks = 10;

  // calibrated_mean_radps: the block's mean rate after the current calibration;
  // offset_sigma_radps: 1-σ of the current offset estimate (largest axis);
  // specific_force_norm_mps2: |mean specific force| after the accelerometer's calibration;
  // gravity_slack_mps2: how far that norm may be off through the calibration's uncertainty.
  bool is_candidate(const BlockStatistics& block, const Eigen::Vector3d& calibrated_mean_radps,
                    double offset_sigma_radps, double specific_force_norm_mps2,
                    double gravity_mps2, double gravity_slack_mps2) const;

  // A block confirmed static: learn the noise from it and extend the open interval.
  void confirm_static(const BlockStatistics& block);
  // The open interval ends (a moving block was confirmed).
  void end_interval() { interval_.accel = {}; interval_.mag = {}; }
  // Every block passes through here so the bootstrap minimum sees them all.
  void observe(const BlockStatistics& block);

  // per-axis, per-sample white-noise variances
  double gyro_noise_var_radps2() const { return gyro_.var; }
  double accel_noise_var_mps4() const { return accel_.var; }
  double mag_noise_var_uT2() const { return mag_.var; }
  std::uint64_t static_blocks() const { return gyro_.confirmed; }

  // fixed noise levels (per axis, per sample, 1-σ); 0 keeps the measured one
  void set_known_noise(double gyro_radps, double accel_mps2, double mag_uT);

 private:
  struct NoiseEstimate {
    double fixed_var = 0.0;   // > 0 when configured
    double min_block_var = 0.0;
    bool has_min = false;
    double confirmed_var_sum = 0.0;
    std::uint64_t confirmed = 0;
    double var = 1e-12;  // noise_var(*this), kept current: read for every tick
  };
  static double noise_var(const NoiseEstimate& n);
  static void refresh(NoiseEstimate& n) { n.var = noise_var(n); }
  static void observe_block(NoiseEstimate& n, const SensorBlockStats& s);

  NoiseEstimate gyro_;
  NoiseEstimate accel_;
  NoiseEstimate mag_;
  struct {
    SensorBlockStats accel;
    SensorBlockStats mag;
  } interval_;
};

}  // namespace imucal::reference
