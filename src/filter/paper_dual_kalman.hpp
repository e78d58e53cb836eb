// The paper's modified dual Kalman filter (Evdokimova & Maslennikov 2023), exactly as
// published, kept so that users can compare against it. Its equations, with the paper's
// numbers, are written down in docs/paper_method.md.
//   filter 1 (eq. 8–9): random walk of the body rate, A^x = I, C^x = I, driven by the raw gyro;
//   filter 2 (eq. 10–11): parameters w = [1/h_x, 1/h_y, 1/h_z (, b_x, b_y, b_z)] (eq. 13),
//     A^w = I, measurement y^w = the eq. 22 reference rate, C^w of eq. 16 (scale) or the
//     linearised eq. 17 (scale_bias): C^w = [diag(x̂_{k|k}) | −I].
// Because eq. 15 takes w as 1 in the products w·b (which makes eq. 17 linear), the offset it
// estimates is really b/h: with a large bias and scale far from 1 the reported bias is off by
// b·(1 − 1/h). That is the published behaviour and is reported as is.
#pragma once

#include "filter/calibrator.hpp"
#include "imucal/filter/coverage.hpp"
#include "filter/guidance.hpp"
#include "filter/kalman.hpp"
#include "reference/axis_angle_reference.hpp"

namespace imucal::filter {

// kParams = 3 (scale) or 6 (scale_bias)
template <int kParams>
class PaperDualKalman final : public Calibrator {
  static_assert(kParams == 3 || kParams == 6);

 public:
  PaperDualKalman(const FilterOptions& options);

  void step(const Tick& tick) override;
  Calibration calibration() const override;
  Eigen::Vector3d rate_estimate_radps() const override { return rate_; }
  void reset(const Calibration& prior) override;
  FilterCounters counters() const override {
    FilterCounters c;
    c.numerical_resets = numerical_resets_;
    return c;
  }

 private:
  Calibration estimate() const;  // the values and σ, without the guidance
  SettleInputs settle_inputs() const;
  void reset_parameters(const Eigen::Vector3d& scale, const Eigen::Vector3d& bias_radps,
                        const Eigen::Vector3d& scale_sigma, const Eigen::Vector3d& bias_sigma);

  FilterOptions options_;
  // filter 1
  StateVector<3> rate_ = StateVector<3>::Zero();  // x̂: smoothed measured body rate, rad/s
  Covariance<3> rate_covariance_ = Covariance<3>::Identity();
  // filter 2
  StateVector<kParams> params_ = StateVector<kParams>::Zero();  // w of eq. 13
  Covariance<kParams> param_covariance_ = Covariance<kParams>::Identity();
  reference::AxisAngleReference reference_;
  CoverageTracker coverage_;
  SettleClock settle_clock_;
  std::uint64_t samples_ = 0;
  std::uint64_t updates_ = 0;
  double first_time_s_ = 0.0;
  double last_time_s_ = 0.0;
  unsigned numerical_resets_ = 0;
};

}  // namespace imucal::filter
