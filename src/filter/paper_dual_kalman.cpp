#include "filter/paper_dual_kalman.hpp"

#include <spdlog/spdlog.h>

#include "filter/settle_rule.hpp"

namespace imucal::filter {
namespace {
// Filter 1's rate above which the device turns, for the coverage; below it, at rest.
constexpr double kPaperMovingRate_radps = 0.05;
}  // namespace

template <int kParams>
PaperDualKalman<kParams>::PaperDualKalman(const FilterOptions& options) : options_(options) {
  const auto& s = options_.paper;
  rate_covariance_ = Covariance<3>::Identity() * (s.rate_measurement_radps * s.rate_measurement_radps);
  reset_parameters(Eigen::Vector3d::Ones(), Eigen::Vector3d::Zero(),
                   Eigen::Vector3d::Constant(s.initial_scale_sigma),
                   Eigen::Vector3d::Constant(s.initial_bias_sigma_radps));
}

template <int kParams>
void PaperDualKalman<kParams>::reset_parameters(const Eigen::Vector3d& scale,
                                                const Eigen::Vector3d& bias_radps,
                                                const Eigen::Vector3d& scale_sigma,
                                                const Eigen::Vector3d& bias_sigma) {
  param_covariance_.setZero();
  for (int i = 0; i < 3; ++i) {
    params_[i] = 1.0 / scale[i];
    // σ(1/h) = σ(h)/h²
    const double sigma_w = scale_sigma[i] / (scale[i] * scale[i]);
    param_covariance_(i, i) = sigma_w * sigma_w;
    if constexpr (kParams == 6) {
      params_[3 + i] = bias_radps[i];
      param_covariance_(3 + i, 3 + i) = bias_sigma[i] * bias_sigma[i];
    }
  }
}

template <int kParams>
void PaperDualKalman<kParams>::reset(const Calibration& prior) {
  reset_parameters(prior.matrix.diagonal(), prior.bias_radps, prior.scale_sigma,
                   prior.bias_sigma_radps);
  reference_.reset();
  coverage_.clear();
  settle_clock_.clear();
}

template <int kParams>
void PaperDualKalman<kParams>::step(const Tick& tick) {
  const auto& s = options_.paper;
  if (samples_ == 0) {
    first_time_s_ = tick.time_s - tick.dt_s;
    coverage_.start(tick.time_s);
  }
  last_time_s_ = tick.time_s;
  ++samples_;
  if (tick.gap_before) {
    reference_.reset();
    coverage_.stretch_lost();
  }

  // filter 1, eq. 8–9: A^x = I, C^x = I
  rate_covariance_.diagonal().array() += s.rate_process_radps * s.rate_process_radps;
  const Covariance<3> r_rate =
      Covariance<3>::Identity() * (s.rate_measurement_radps * s.rate_measurement_radps);
  joseph_update<3, 3>(rate_, rate_covariance_, tick.gyro_radps - rate_, Covariance<3>::Identity(),
                      r_rate);
  if (settle_clock_.wants_sample(last_time_s_ - first_time_s_)) {
    const Calibration c = estimate();
    settle_clock_.record(c.time_s, parameter_sigmas(c, settle_inputs()));
  }
  const bool moving = rate_.norm() > kPaperMovingRate_radps;
  if (moving) coverage_.add_motion(rate_, tick.dt_s);
  if (!moving && tick.has_accel && tick.accel_fresh) coverage_.rest(tick.accel_mps2);

  if (!tick.has_accel || !tick.has_mag || !tick.accel_fresh) return;
  const auto reference_rate = reference_.update(tick.time_s, tick.accel_mps2, tick.mag_uT);
  if (!reference_rate) return;

  // filter 2, eq. 10–11 with C^w of eq. 16 / 17
  param_covariance_.diagonal().array() += s.param_process * s.param_process;
  MeasurementMatrix<3, kParams> C = MeasurementMatrix<3, kParams>::Zero();
  C.template leftCols<3>() = rate_.asDiagonal();
  if constexpr (kParams == 6) C.template rightCols<3>() = -Eigen::Matrix3d::Identity();
  const StateVector<3> innovation = *reference_rate - C * params_;
  const Covariance<3> r_reference = Covariance<3>::Identity() *
      (s.reference_measurement_radps * s.reference_measurement_radps);
  if (joseph_update<kParams, 3>(params_, param_covariance_, innovation, C, r_reference).applied) {
    ++updates_;
    coverage_.fix_accepted(tick.time_s);  // every reference rate is a fix of the turn so far
  }

  if (!params_.allFinite() || !all_finite<kParams>(param_covariance_)) {
    ++numerical_resets_;
    spdlog::warn("paper filter: non-finite parameter covariance, parameters reset to the prior");
    reset_parameters(Eigen::Vector3d::Ones(), Eigen::Vector3d::Zero(),
                     Eigen::Vector3d::Constant(s.initial_scale_sigma),
                     Eigen::Vector3d::Constant(s.initial_bias_sigma_radps));
  }
}

template <int kParams>
SettleInputs PaperDualKalman<kParams>::settle_inputs() const {
  SettleInputs in;
  in.prior_sigma[static_cast<std::size_t>(ParameterKind::gyro_scale)] = options_.paper.initial_scale_sigma;
  in.prior_sigma[static_cast<std::size_t>(ParameterKind::gyro_offset)] = options_.paper.initial_bias_sigma_radps;
  in.observable_fraction = 0.5;
  return in;
}

template <int kParams>
Calibration PaperDualKalman<kParams>::calibration() const {
  Calibration c = estimate();
  c.coverage = coverage_.report(last_time_s_, false);
  assess(c, options_.targets, settle_inputs(), &settle_clock_);
  return c;
}

template <int kParams>
Calibration PaperDualKalman<kParams>::estimate() const {
  Calibration c;
  c.method = Method::paper;
  c.model = kParams == 3 ? GyroModel::scale : GyroModel::scale_bias;
  c.reference = Reference::attitude;
  c.matrix.setZero();
  const double prior_w_sigma = options_.paper.initial_scale_sigma;
  // observable below half the prior σ of w
  const SettleRule rule{0.5};
  for (int i = 0; i < 3; ++i) {
    const double w = params_[i];
    c.matrix(i, i) = 1.0 / w;
    c.scale_sigma[i] = std::sqrt(param_covariance_(i, i)) / (w * w);
    if constexpr (kParams == 6) {
      c.bias_radps[i] = params_[3 + i];  // as published (really b/h, see the header)
      c.bias_sigma_radps[i] = std::sqrt(param_covariance_(3 + i, 3 + i));
    }
    c.observable[i] = rule.observable(std::sqrt(param_covariance_(i, i)), prior_w_sigma);
  }
  c.samples = samples_;
  c.updates = updates_;
  c.time_s = samples_ ? last_time_s_ - first_time_s_ : 0.0;
  return c;
}

template class PaperDualKalman<3>;
template class PaperDualKalman<6>;

}  // namespace imucal::filter
