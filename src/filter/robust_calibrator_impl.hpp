// The robust calibrator's definitions, for its explicit instantiations: each instantiation file
// compiles a few of them, so that a build spreads the work over its cores.
#pragma once

#include "filter/robust_calibrator.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "filter/gyro_report.hpp"
#include "filter/robust_constants.hpp"
#include "filter/settle_rule.hpp"
#include "filter/stretch_update.hpp"
#include "filter/zero_rate_update.hpp"
#include "math/so3.hpp"

namespace imucal::filter {

template <int kParams, int kRefParams>
RobustCalibrator<kParams, kRefParams>::RobustCalibrator(const FilterOptions& options)
    : options_(options),
      settings_(options.robust),
      offset_walk_(options.robust.bias_instability_radps_per_sqrt_s) {
  static_.pending_ticks.reserve(robust::kMaxPendingTicks);
  bootstrap_.pending_ticks.reserve(robust::kMaxPendingTicks);
  detector_.set_known_noise(settings_.gyro_noise_radps, settings_.accel_noise_mps2,
                            settings_.mag_noise_uT);
  accel_estimated_ = options.accel_model != AccelModel::none;
  accel_scale_estimated_ =
      options.accel_model == AccelModel::scale_bias || options.accel_model == AccelModel::full;
  accel_misalignment_estimated_ = options.accel_model == AccelModel::full;
  if (accel_misalignment_estimated_ && kRefParams != RefModel::kParams)
    throw std::logic_error("RobustCalibrator: the full accelerometer model needs all of r");
  if (accel_estimated_ && !kCarriesAccel)
    throw std::logic_error("RobustCalibrator: an accelerometer model needs its errors in r");
  mag_estimated_ = options.mag_model != MagModel::none && options.reference == Reference::attitude;
  if (mag_estimated_ && !kCarriesHardIron)
    throw std::logic_error("RobustCalibrator: a magnetometer model needs the hard iron in r");
  fits_.configure({accel_estimated_, accel_scale_estimated_, accel_misalignment_estimated_, mag_estimated_,
                   options.mag_model == MagModel::soft_iron},
                  settings_.gravity_mps2, settings_.gravity_norm_floor_mps2, settings_.initial_accel_scale_sigma,
                  settings_.initial_hard_iron_sigma_uT, settings_.initial_soft_iron_sigma);
  AccelCalibration accel;
  accel.bias_sigma_mps2.setConstant(settings_.initial_accel_bias_sigma_mps2);
  accel.scale_sigma.setConstant(settings_.initial_accel_scale_sigma);
  accel.matrix_sigma.setConstant(settings_.initial_accel_misalignment_sigma);
  MagCalibration mag;
  mag.hard_iron_sigma_uT.setConstant(settings_.initial_hard_iron_sigma_uT);
  mag.soft_iron_sigma.setConstant(settings_.initial_soft_iron_sigma);
  set_prior(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(),
            Eigen::Vector3d::Constant(settings_.initial_scale_sigma),
            Eigen::Vector3d::Constant(settings_.initial_bias_sigma_radps),
            settings_.initial_misalignment_sigma, accel, mag);
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::set_prior(const Eigen::Matrix3d& h, const Eigen::Vector3d& bias,
                                          const Eigen::Vector3d& scale_sigma,
                                          const Eigen::Vector3d& bias_sigma,
                                          double misalignment_sigma,
                                          const AccelCalibration& accel,
                                          const MagCalibration& mag) {
  Track& t = static_;
  t.theta = Model::from_physical(h, bias);
  t.ref.setZero();
  t.P.setZero();
  // the reference errors (eq. 4.1, 4.2); those not estimated keep zero variance
  if constexpr (kRefParams > 0) {
    for (int i = 0; i < 3; ++i) {
      if (accel_estimated_) {
        t.ref[RefModel::kAccelBiasAt + i] = accel.bias_mps2[i];
        const double s = accel.bias_sigma_mps2[i];
        t.P(kRefAt + RefModel::kAccelBiasAt + i, kRefAt + RefModel::kAccelBiasAt + i) = s * s;
      }
      if (accel_scale_estimated_) {
        t.ref[RefModel::kAccelScaleAt + i] = accel.matrix(i, i) - 1.0;
        const double s = accel.scale_sigma[i];
        t.P(kRefAt + RefModel::kAccelScaleAt + i, kRefAt + RefModel::kAccelScaleAt + i) = s * s;
      }
      if constexpr (kCarriesHardIron) {
        if (mag_estimated_) {
          t.ref[RefModel::kHardIronAt + i] = mag.hard_iron_uT[i];
          const double s = mag.hard_iron_sigma_uT[i];
          t.P(kRefAt + RefModel::kHardIronAt + i, kRefAt + RefModel::kHardIronAt + i) = s * s;
        }
      }
    }
    if constexpr (kRefParams == RefModel::kParams) {
      for (int k = 0; k < 3; ++k) {
        if (!accel_misalignment_estimated_) continue;
        const int row = RefModel::misalignment_row(k), col = RefModel::misalignment_col(k);
        t.ref[RefModel::kAccelMisalignmentAt + k] = accel.matrix(row, col);
        const double s = accel.matrix_sigma(row, col);
        const int at = kRefAt + RefModel::kAccelMisalignmentAt + k;
        t.P(at, at) = s * s;
      }
    }
  }
  // the fits start from the same prior; one that already knows the errors needs no fit first
  fits_.reset(accel, mag, prior_found_);
  if constexpr (kCarriesHardIron) {
    // a prior whose soft iron is known: the tracks carry the hard iron of corrected readings
    if (fits_.corrects_soft_iron()) {
      const int at = kRefAt + RefModel::kHardIronAt;
      t.ref.template segment<3>(RefModel::kHardIronAt) = fits_.handed_hard_iron_uT();
      t.P.template block<3, 3>(at, at) = fits_.handed_hard_iron_covariance_uT2();
    }
  }
  for (int i = 0; i < 3; ++i) {
    // σ(1/h) = σ(h)/h²
    const double hii = h(i, i);
    const double sigma_w = scale_sigma[i] / (hii * hii);
    const int wi = kParams == 12 ? 4 * i : i;
    t.P(3 + wi, 3 + wi) = sigma_w * sigma_w;
    if constexpr (Model::kHasBias) {
      t.P(3 + Model::kBiasIndex + i, 3 + Model::kBiasIndex + i) = bias_sigma[i] * bias_sigma[i];
    }
  }
  if constexpr (kParams == 12) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (r != c) t.P(3 + 3 * r + c, 3 + 3 * r + c) = misalignment_sigma * misalignment_sigma;
  }
  t.segment_updates = 0;
  t.last_process_noise_time_s = now_s_;
  t.last_process_noise_temperature_degC = temperature_degC_;
  prior_theta_ = t.theta;
  prior_ref_ = t.ref;
  prior_param_cov_ = t.P.template bottomRightCorner<kState - 3, kState - 3>();
  restart_stream();
  sync_bootstrap();
  bootstrap_active_ = true;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::estimate_accel_scale_too() {
  if constexpr (kCarriesAccel) {
    spdlog::warn(
        "robust filter: the accelerometer's rests do not fit its offsets alone (χ² per pose {:.1f}); "
        "estimating its scale factors too (filter.accel_model \"scale_bias\")",
        fits_.offsets_alone_misfit());
    // the tracks took the scale as exact so far: they start again, its prior σ now in the prior
    accel_scale_estimated_ = true;
    const double var = settings_.initial_accel_scale_sigma * settings_.initial_accel_scale_sigma;
    for (int i = 0; i < 3; ++i) {
      const int at = kRefAt - 3 + RefModel::kAccelScaleAt + i;  // in the parameters' block
      prior_param_cov_.row(at).setZero();
      prior_param_cov_.col(at).setZero();
      prior_param_cov_(at, at) = var;
    }
    restart_tracks_from_prior(true);
  }
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::reset(const Calibration& prior) {
  // back to the models the user chose (a fit may have found more errors than those), and those
  // a fit had found when the prior was saved
  prior_found_.accel_scale = grown_from(options_.accel_model, prior.accel_model);
  prior_found_.soft_iron = grown_from(options_.mag_model, prior.mag_model);
  accel_scale_estimated_ = options_.accel_model == AccelModel::scale_bias ||
                           options_.accel_model == AccelModel::full || prior_found_.accel_scale;
  double misalignment_sigma = settings_.initial_misalignment_sigma;
  if (prior.model == GyroModel::full && prior.matrix_sigma.maxCoeff() > 0.0)
    misalignment_sigma = prior.matrix_sigma.maxCoeff();
  AccelCalibration accel;
  accel.bias_sigma_mps2.setConstant(settings_.initial_accel_bias_sigma_mps2);
  accel.scale_sigma.setConstant(settings_.initial_accel_scale_sigma);
  accel.matrix_sigma.setConstant(settings_.initial_accel_misalignment_sigma);
  if (prior.accel_model != AccelModel::none) {
    accel = prior.accel;
    accel.bias_sigma_mps2 = accel.bias_sigma_mps2.cwiseMax(1e-6);
    accel.scale_sigma = accel.scale_sigma.cwiseMax(1e-7);
    if (prior.accel_model == AccelModel::bias)
      accel.scale_sigma.setConstant(settings_.initial_accel_scale_sigma);
    if (prior.accel_model != AccelModel::full)
      accel.matrix_sigma.setConstant(settings_.initial_accel_misalignment_sigma);
    accel.matrix_sigma = accel.matrix_sigma.cwiseMax(1e-7);
  }
  MagCalibration mag;
  mag.hard_iron_sigma_uT.setConstant(settings_.initial_hard_iron_sigma_uT);
  mag.soft_iron_sigma.setConstant(settings_.initial_soft_iron_sigma);
  if (prior.mag_model != MagModel::none) {
    mag = prior.mag;
    mag.hard_iron_sigma_uT = mag.hard_iron_sigma_uT.cwiseMax(1e-4);
    if (prior.mag_model != MagModel::soft_iron) {  // a soft iron it never estimated
      mag.soft_iron.setIdentity();
      mag.soft_iron_sigma.setConstant(settings_.initial_soft_iron_sigma);
    }
    mag.soft_iron_sigma = mag.soft_iron_sigma.cwiseMax(1e-6);
  }
  coverage_.clear();
  settle_clock_.clear();
  offset_walk_.reset(settings_.bias_instability_radps_per_sqrt_s);
  has_walk_rest_attitude_ = false;
  // the prior's offset holds at its temperature, where the ticks' thermal correction is zero
  thermal_active_ = false;
  thermal_prior_.reset();
  if (prior.has_thermal) thermal_prior_ = prior.thermal;
  set_prior(prior.matrix, prior.bias_radps, prior.scale_sigma.cwiseMax(1e-6),
            prior.bias_sigma_radps.cwiseMax(1e-7), misalignment_sigma, accel, mag);
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::drop_attitude() {
  coverage_.stretch_lost();
  static_.drop_attitude();
  bootstrap_.drop_attitude();
  gates_.forget_dip_reference();
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::sync_bootstrap() {
  // a copy of the static track's state; the stretch starts afresh (no tick copies)
  bootstrap_.theta = static_.theta;
  bootstrap_.ref = static_.ref;
  bootstrap_.P = static_.P;
  bootstrap_.R_nav_from_body = static_.R_nav_from_body;
  bootstrap_.attitude_valid = static_.attitude_valid;
  bootstrap_.gravity_nav = static_.gravity_nav;
  bootstrap_.mag_nav = static_.mag_nav;
  bootstrap_.has_gravity_nav = static_.has_gravity_nav;
  bootstrap_.has_mag_nav = static_.has_mag_nav;
  bootstrap_.last_process_noise_time_s = static_.last_process_noise_time_s;
  bootstrap_.last_process_noise_temperature_degC = static_.last_process_noise_temperature_degC;
  bootstrap_.segment_updates = static_.segment_updates;
  bootstrap_.clear_pending();
}

template <int kParams, int kRefParams>
const typename RobustCalibrator<kParams, kRefParams>::Track& RobustCalibrator<kParams, kRefParams>::published() const {
  return static_.segment_updates > 0 || bootstrap_.segment_updates == 0 ? static_ : bootstrap_;
}

template <int kParams, int kRefParams>
double RobustCalibrator<kParams, kRefParams>::worst_scale_sigma(const Track& track) const {
  const auto d = track.P.diagonal().template segment<kParams>(Track::kParamsAt);
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) worst = std::max(worst, d[kParams == 12 ? 4 * i : i]);
  return std::sqrt(worst);
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::restart_stream() {
  drop_attitude();
  segmenter_.restart();
  static_fix_ = StaticFix{};
  zero_rate_ = reference::BlockStatistics{};
  thermal_rest_ = ThermalRest{};
  walk_rest_ = WalkRest{};
  detector_.end_interval();
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::anchor_attitude(Track& track, const StaticDirections& d) {
  track.drop_attitude();
  // The fix defines the track's navigation frame: body = nav at this moment.
  track.P.template topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * d.gravity_var;
  track.gravity_nav = NavDirection{Eigen::Matrix3d::Identity(), d.accel_reading};
  track.has_gravity_nav = true;
  if (d.mag_ok) {
    track.mag_nav = NavDirection{Eigen::Matrix3d::Identity(), d.mag_reading};
    track.has_mag_nav = true;
  }
  track.attitude_valid = true;
}

template <int kParams, int kRefParams>
double RobustCalibrator<kParams, kRefParams>::offset_sigma_radps() const {
  if constexpr (!Model::kHasBias) return 0.0;
  const auto d = published().P.diagonal().template segment<3>(3 + Model::kBiasIndex);
  return std::sqrt(std::max(d.maxCoeff(), 0.0));
}

template <int kParams, int kRefParams>
Eigen::Vector3d RobustCalibrator<kParams, kRefParams>::corrected_field_reading(const Eigen::Vector3d& mag_uT) const {
  return fits_.corrects_soft_iron() ? Eigen::Vector3d(fits_.soft_iron_inverse() * mag_uT) : mag_uT;
}

template <int kParams, int kRefParams>
bool RobustCalibrator<kParams, kRefParams>::mag_usable() const {
  return options_.reference == Reference::attitude && (!mag_estimated_ || fits_.hard_iron_handed_over());
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::observe_hard_iron(const Eigen::Vector3d& mag_uT, double time_s,
                                                              double noise_var_uT2) {
  const bool field_served = fits_.hard_iron_handed_over();
  const ReferenceErrorFits::FieldEvent event = fits_.observe_field(mag_uT, time_s, noise_var_uT2);
  if (event == ReferenceErrorFits::FieldEvent::none) return;
  if (event == ReferenceErrorFits::FieldEvent::soft_iron_found) {
    spdlog::warn(
        "robust filter: the magnetometer's readings lie on an ellipsoid, not a sphere (soft iron); "
        "estimating it too (filter.mag_model \"soft_iron\")");
    // what the field taught the tracks rested on a wrong model (eq. 5.7)
    if (field_served) restart_tracks_from_prior(true);
    restart_stream();
    return;
  }
  // The fit's estimate and covariance become the tracks' prior of h: the field has not served
  // as a reference so far, so h is uncorrelated with everything else there (eq. 5.3).
  if constexpr (kCarriesHardIron) {
    for (Track* track : {&static_, &bootstrap_}) {
      track->ref.template segment<3>(RefModel::kHardIronAt) = fits_.handed_hard_iron_uT();
      const int at = kRefAt + RefModel::kHardIronAt;
      track->P.template middleRows<3>(at).setZero();
      track->P.template middleCols<3>(at).setZero();
      track->P.template block<3, 3>(at, at) = fits_.handed_hard_iron_covariance_uT2();
    }
  }
  // From here on every reading is corrected by the soft iron (eq. 5.5): the blocks and
  // attitudes gathered from uncorrected ones are dropped.
  if (fits_.corrects_soft_iron()) restart_stream();
}

template <int kParams, int kRefParams>
typename ReferenceErrorModel::Params RobustCalibrator<kParams, kRefParams>::correction_ref() const {
  return fits_.correction_ref(full_ref(published().ref));
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::restart_tracks_from_prior(bool keep_start) {
  // Until the accelerometer's errors were known, the gyro's comparisons rested on their prior
  // (considered, eq. 3.8): honest, but weak and linearised far from the truth. The tracks start
  // again from the prior, with the fits' estimates and covariances as the prior of r, which
  // are uncorrelated with θ: neither fit used the gyro (eq. 4.9, 5.3).
  // keep_start: the means of W's diagonal and of the offset are kept, with the prior's
  // covariance, and all of θ's estimate is where the bootstrap's iterations start (eq. 4.9).
  // Restarted from the prior's mean in the middle of a motion, with gravity as the only
  // reference, the iterate can settle in a wrong basin. The misalignment keeps the prior's
  // mean: its prior σ is small, and a mean learnt against the prior accelerometer would bias it.
  const typename Model::Params start_theta = static_.theta;
  static_.theta = prior_theta_;
  if (keep_start) {
    for (int i = 0; i < 3; ++i) {
      const int wi = kParams == 12 ? 4 * i : i;
      static_.theta[wi] = start_theta[wi];
    }
    if constexpr (Model::kHasBias)
      static_.theta.template segment<3>(Model::kBiasIndex) = start_theta.template segment<3>(Model::kBiasIndex);
  }
  static_.ref = prior_ref_;
  static_.P.setZero();
  static_.P.template bottomRightCorner<kState - 3, kState - 3>() = prior_param_cov_;
  if constexpr (kRefParams > 0) {
    const auto replace = [&](int at, int count, const RefModel::Params& value,
                             const AccelPoseFit::Covariance& cov) {
      // the rows and columns of these components: the fit's, and none with θ or the attitude
      for (int i = at; i < at + count && i < kRefParams; ++i) {
        static_.ref[i] = value[i];
        static_.P.row(kRefAt + i).setZero();
        static_.P.col(kRefAt + i).setZero();
        for (int j = 0; j < kRefParams; ++j) {
          static_.P(kRefAt + i, kRefAt + j) = cov(i, j);
          static_.P(kRefAt + j, kRefAt + i) = cov(j, i);
        }
      }
    };
    if (accel_estimated_ && fits_.accel_handed_over()) {
      const AccelPoseFit& fit = fits_.accel_fit();
      replace(RefModel::kAccelBiasAt, 6, fit.estimate(), fit.covariance());
      replace(RefModel::kAccelMisalignmentAt, 3, fit.estimate(), fit.covariance());
    }
    if (mag_estimated_ && fits_.hard_iron_handed_over()) {
      RefModel::Params h = RefModel::Params::Zero();
      AccelPoseFit::Covariance cov = AccelPoseFit::Covariance::Zero();
      h.template segment<3>(RefModel::kHardIronAt) = fits_.handed_hard_iron_uT();
      cov.template block<3, 3>(RefModel::kHardIronAt, RefModel::kHardIronAt) =
          fits_.handed_hard_iron_covariance_uT2();
      replace(RefModel::kHardIronAt, 3, h, cov);
    }
  }
  static_.segment_updates = 0;
  static_.last_process_noise_time_s = now_s_;
  static_.last_process_noise_temperature_degC = temperature_degC_;
  drop_attitude();
  sync_bootstrap();
  if (keep_start) bootstrap_.theta = start_theta;
  bootstrap_active_ = true;
}

template <int kParams, int kRefParams>
double RobustCalibrator<kParams, kRefParams>::gravity_slack_mps2() const {
  if constexpr (kRefParams == 0) {
    return 0.0;
  } else {
    if (!accel_estimated_) return 0.0;
    // |f| moves by ≈ u·δba + g·(u ⊙ u)·δka + g·δma: bounded by the worst σ of each on every
    // axis, the pose fit's until it hands over
    RefModel::Params var = full_ref(published().P.diagonal().template segment<kRefParams>(kRefAt));
    if (!fits_.accel_handed_over()) var = fits_.accel_fit().covariance().diagonal();
    const double bias_var = var.template segment<3>(RefModel::kAccelBiasAt).maxCoeff();
    const double scale_var = var.template segment<3>(RefModel::kAccelScaleAt).maxCoeff();
    const double misalignment_var = var.template segment<3>(RefModel::kAccelMisalignmentAt).maxCoeff();
    return robust::kGateSigmas * (std::sqrt(bias_var) + settings_.gravity_mps2 * (std::sqrt(scale_var) +
                                                                          std::sqrt(misalignment_var)));
  }
}

template <int kParams, int kRefParams>
double RobustCalibrator<kParams, kRefParams>::field_norm_slack_uT() const {
  if constexpr (!kCarriesHardIron) {
    return 0.0;
  } else {
    if (!mag_estimated_) return 0.0;
    const auto d = published().P.diagonal().template segment<3>(kRefAt + RefModel::kHardIronAt);
    return robust::kGateSigmas * std::sqrt(2.0 * d.maxCoeff());  // both norms move with h
  }
}

template <int kParams, int kRefParams>
double RobustCalibrator<kParams, kRefParams>::dip_slack_rad() const {
  if (!estimates_reference_errors()) return 0.0;
  const double g = settings_.gravity_mps2;
  const double field = std::max(mag_norm_ref_uT(), 1.0);
  return gravity_slack_mps2() / g + field_norm_slack_uT() / field;
}

template <int kParams, int kRefParams>
double RobustCalibrator<kParams, kRefParams>::mag_norm_ref_uT() const {
  return gates_.reference_strength_uT(full_ref(published().ref));
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::step(const Tick& tick) {
  if (samples_ == 0) {
    first_time_s_ = tick.time_s - tick.dt_s;
    static_.last_process_noise_time_s = first_time_s_;
    bootstrap_.last_process_noise_time_s = first_time_s_;
    coverage_.start(tick.time_s);
  }
  ++samples_;
  now_s_ = tick.time_s;
  if (tick.gap_before && samples_ > 1) {
    ++counters_.gaps;
    restart_stream();
  }

  const Eigen::Vector3d gyro_radps = thermally_corrected_gyro(tick);
  const double gyro_var = detector_.gyro_noise_var_radps2();
  const Eigen::Vector3d rate = Model::rate(published().theta, gyro_radps);

  // filter 1: random walk of the calibrated rate
  const double q = settings_.rate_process_radps * settings_.rate_process_radps;
  rate_var_ += q;
  const double gain = rate_var_ / (rate_var_ + gyro_var);
  rate_ += gain * (rate - rate_);
  rate_var_ *= (1.0 - gain);

  MotionBlock& block = segmenter_.current();
  block.add_gyro(GyroTick{gyro_radps, tick.dt_s});
  block.temperature_degC = temperature_degC_;
  if (tick.accel_fresh) block.stats.accel.add(tick.accel_mps2);
  if (tick.mag_fresh && options_.reference == Reference::attitude) {
    // a value repeated exactly is the sensor holding its last sample, not a new one
    const bool held = tick.mag_uT == last_mag_uT_;
    last_mag_uT_ = tick.mag_uT;
    // (a soft-iron handover restarts the stream, and the block with it)
    if (!held && mag_estimated_) observe_hard_iron(tick.mag_uT, tick.time_s, detector_.mag_noise_var_uT2());
    const Eigen::Vector3d mag_uT = corrected_field_reading(tick.mag_uT);
    // nor is it another measurement: counted again, it would shrink the block's spread and the
    // variance of its mean, and make the magnetic fixes claim more than the sensor measured
    if (!held) block.stats.mag.add(mag_uT);
    // the bootstrap needs only coarse fixes: one a second keeps its iterate in the basin
    const double fix_rate_hz = std::min(settings_.mag_fix_rate_hz, robust::kBootstrapFixRate_hz);
    if (!held && bootstrap_active_ && mag_usable() &&
        tick.time_s - last_mag_fix_time_s_ >= 1.0 / fix_rate_hz)
      block.offer_mag_fix(mag_uT, rate, tick.mag_age_s);
  }
  if (block.full()) close_block();
  if (settle_clock_.wants_sample(now_s_ - first_time_s_)) {
    const Calibration c = estimate();
    settle_clock_.record(c.time_s, parameter_sigmas(c, settle_inputs(c.accel_model)));
  }
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::close_block() {
  const reference::BlockStatistics& stats = segmenter_.current().stats;
  detector_.observe(stats);
  if (mag_estimated_ && stats.mag.count > 0) observe_field_coverage(stats.mag);
  const Eigen::Vector3d mean_rate = Model::rate(published().theta, stats.gyro.mean());
  const double force_norm_mps2 = RefModel::specific_force(correction_ref(), stats.accel.mean()).norm();
  const bool candidate = detector_.is_candidate(stats, mean_rate, offset_sigma_radps(), force_norm_mps2,
                                                settings_.gravity_mps2, gravity_slack_mps2());
  segmenter_.close(candidate, [this](MotionBlock& block, bool is_static) { commit(block, is_static); });
}

template <int kParams, int kRefParams>
bool RobustCalibrator<kParams, kRefParams>::bootstrap_wanted() const {
  return worst_scale_sigma(static_) > robust::kBootstrapScaleSigma;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::commit(MotionBlock& block, bool is_static) {
  if (is_static) {
    ++counters_.static_blocks;
    detector_.confirm_static(block.stats);
    add_walk_rest(block);
    add_thermal_rest(block);
    // zero-rate updates over a few blocks at once: the same information, a tenth of the updates
    zero_rate_.gyro.sum += block.stats.gyro.sum;
    zero_rate_.gyro.count += block.stats.gyro.count;
    zero_rate_.duration_s += block.stats.duration_s;
    if (zero_rate_.duration_s >= robust::kZeroRateSpan_s) flush_zero_rate();
    // the attitude is held through a static block: its gyro samples served the zero-rate update
    static_fix_.accel.sum += block.stats.accel.sum;
    static_fix_.accel.count += block.stats.accel.count;
    static_fix_.mag.sum += block.stats.mag.sum;
    static_fix_.mag.count += block.stats.mag.count;
    static_fix_.span_s += block.stats.duration_s;
    static_fix_.interval_s += block.stats.duration_s;
    if (static_fix_.span_s >= settings_.fix_interval_s) {
      flush_zero_rate();
      emit_static_fixes();
    }
    return;
  }
  ++counters_.moving_blocks;
  close_walk_rest();
  coverage_.add_motion(Model::rate(published().theta, block.stats.gyro.mean()), block.stats.duration_s);
  flush_zero_rate();
  close_thermal_rest();
  if (static_fix_.accel.count > 0 && static_fix_.interval_s >= settings_.static_min_s)
    emit_static_fixes();
  static_fix_ = StaticFix{};
  detector_.end_interval();

  // while the bootstrap runs, the static track's update starts from the bootstrap's θ and
  // integrates its stretch there: integrating it at its own θ tick by tick would be wasted
  append_pending(static_, block.ticks.data(), block.tick_count, bootstrap_active_);
  if (bootstrap_active_) bootstrap_motion_fixes(block);
}

template <int kParams, int kRefParams>
bool RobustCalibrator<kParams, kRefParams>::bootstrap_brief_stop_fix(const MotionBlock& block) {
  // Without a magnetometer the bootstrap has only gravity: at a brief stop in the motion (low
  // rate, |a| ≈ g) the specific force is gravity up to the hand's linear acceleration, a tilt
  // error of a few degrees — coarse, but enough to keep the static track's iterate in its basin.
  Track& t = bootstrap_;
  if (mag_usable() || !t.attitude_valid || !t.has_gravity_nav || block.stats.accel.count == 0)
    return false;
  const Eigen::Vector3d a = block.stats.accel.mean();
  const double excess_mps2 =
      std::abs(RefModel::specific_force(full_ref(t.ref), a).norm() - settings_.gravity_mps2);
  if (excess_mps2 > robust::kBriefStopGravity_mps2 + gravity_slack_mps2() ||
      Model::rate(t.theta, block.stats.gyro.mean()).norm() > robust::kBriefStopRate_radps)
    return false;
  append_pending(t, block.ticks.data(), block.tick_count);
  const double tilt_rad = excess_mps2 / settings_.gravity_mps2;
  const double var = robust::kBriefStopTilt_rad * robust::kBriefStopTilt_rad + tilt_rad * tilt_rad;
  const std::array<DirectionFix, 1> fixes{
      DirectionFix{a, &t.gravity_nav, ReferenceSensor::accel, var, &brief_stop_scale_}};
  segment_update<1>(t, fixes, t);
  return true;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::add_walk_rest(const MotionBlock& block) {
  // the raw gyro, as for the thermal fit: the block's ticks lost k̂·(T − T_ref) (eq. 6.4)
  const double count = static_cast<double>(block.stats.gyro.count);
  walk_rest_.raw_sum_radps += block.stats.gyro.sum;
  if (thermal_active_) {
    const double warmed_degC = block.temperature_degC - thermal_.reference_degC();
    walk_rest_.raw_sum_radps += count * warmed_degC * thermal_slope_radps_per_degC_;
    walk_rest_.temperature_sum_degC += count * block.temperature_degC;
  }
  walk_rest_.count += count;
  walk_rest_.duration_s += block.stats.duration_s;
  walk_rest_.end_time_s = now_s_;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::close_walk_rest() {
  const WalkRest rest = walk_rest_;
  walk_rest_ = WalkRest{};
  if (rest.duration_s < robust::kOffsetWalkMinRest_s || rest.count <= 0.0) return;
  // eq. 6.10: the rest's mean and its noise, and how far the body turned since the last rest
  OffsetWalkEstimator::Rest r;
  r.mean_radps = rest.raw_sum_radps / rest.count;
  r.temperature_degC = rest.temperature_sum_degC / rest.count;
  r.mean_var_radps2.setConstant(detector_.gyro_noise_var_radps2() / rest.count +
                                robust::kZeroRateFloor_radps * robust::kZeroRateFloor_radps);
  r.time_s = rest.end_time_s - 0.5 * rest.duration_s;
  r.turned_since_previous_rad = 3.14159;  // unknown: the largest change of the Earth's rate
  if (static_.attitude_valid && has_walk_rest_attitude_)
    r.turned_since_previous_rad = so3::log(walk_rest_attitude_.transpose() * static_.R_nav_from_body).norm();
  has_walk_rest_attitude_ = static_.attitude_valid;
  walk_rest_attitude_ = static_.R_nav_from_body;
  offset_walk_.add_rest(r);
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::flush_zero_rate() {
  if constexpr (Model::kHasBias) {
    if (zero_rate_.gyro.count > 0) {
      zero_rate_update(static_, zero_rate_);
      if (bootstrap_active_) zero_rate_update(bootstrap_, zero_rate_);
    }
  }
  zero_rate_ = reference::BlockStatistics{};
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::bootstrap_motion_fixes(MotionBlock& block) {
  Track& t = bootstrap_;
  if (bootstrap_brief_stop_fix(block)) return;
  if (!(block.has_mag_fix && t.attitude_valid)) {
    append_pending(t, block.ticks.data(), block.tick_count);
    return;
  }
  append_pending(t, block.ticks.data(), block.mag_fix_ticks);
  // the field as the body saw it at the end of the fix's tick
  const Eigen::Matrix3d age_rotation = so3::exp(-block.mag_fix_rate_radps * block.mag_fix_age_s);
  const Eigen::Vector3d reading = block.mag_fix_measured_uT;
  const double norm = RefModel::field(full_ref(t.ref), reading).norm();
  if (!gates_.strength_passes(norm, mag_norm_ref_uT(), settings_.field_norm_gate, field_norm_slack_uT())) {
    ++counters_.gated_magnetic;
  } else if (norm > 0.0) {
    if (!t.has_mag_nav) {
      propagate_pending(t);
      t.mag_nav = NavDirection{t.R_nav_from_body * age_rotation, reading};
      t.has_mag_nav = true;
      gates_.offer_strength_reference(reading);
    } else {
      const double timing_rad = block.mag_fix_rate_radps.norm() * settings_.mag_timing_s;
      const double var = detector_.mag_noise_var_uT2() / (norm * norm) +
                         settings_.heading_floor_rad * settings_.heading_floor_rad +
                         timing_rad * timing_rad + fits_.soft_iron_direction_var();
      const std::array<DirectionFix, 1> fixes{DirectionFix{
          reading, &t.mag_nav, ReferenceSensor::mag, var, &motion_mag_scale_, age_rotation}};
      if (segment_update<1>(t, fixes, t)) ++counters_.mag_fixes;
    }
    last_mag_fix_time_s_ = now_s_;
  }
  append_pending(t, block.ticks.data() + block.mag_fix_ticks,
                 block.tick_count - block.mag_fix_ticks);
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::emit_static_fixes() {
  if (static_fix_.accel.count == 0) return;
  const StaticDirections d = static_directions();
  if (bootstrap_active_) static_update(bootstrap_, d, bootstrap_);
  // the static track's iterate starts where the bootstrap stands (the same when inactive)
  static_update(static_, d, bootstrap_);
  bootstrap_active_ = bootstrap_wanted();
  if (!bootstrap_active_) sync_bootstrap();

  static_fix_.accel = {};
  static_fix_.mag = {};
  static_fix_.span_s = 0.0;
}

template <int kParams, int kRefParams>
typename RobustCalibrator<kParams, kRefParams>::StaticDirections
RobustCalibrator<kParams, kRefParams>::static_directions() {
  const bool have_mag = static_fix_.mag.count > 0 && options_.reference == Reference::attitude;
  StaticDirections d;
  const RefModel::Params r = correction_ref();
  d.accel_reading = static_fix_.accel.mean();
  const Eigen::Vector3d f = RefModel::specific_force(r, d.accel_reading);
  coverage_.rest(f);
  const double accel_var = detector_.accel_noise_var_mps4();
  // eq. 4.8: the pose fit, before anything else uses this fix: a handover restarts the tracks
  // (eq. 4.9), and this fix then anchors them
  const ReferenceErrorFits::PoseEvent pose_event =
      fits_.observe_static_accel(d.accel_reading, accel_var / static_fix_.accel.count, f.normalized());
  if (pose_event == ReferenceErrorFits::PoseEvent::scale_found) estimate_accel_scale_too();
  if (pose_event == ReferenceErrorFits::PoseEvent::handed_over) restart_tracks_from_prior(true);
  d.gravity_var = accel_var / (static_fix_.accel.count * f.squaredNorm()) +
                  settings_.tilt_floor_rad * settings_.tilt_floor_rad;
  d.gravity_norm_var =
      accel_var / static_fix_.accel.count + settings_.gravity_norm_floor_mps2 * settings_.gravity_norm_floor_mps2;

  d.mag_ok = have_mag;
  d.mag_reading = Eigen::Vector3d::UnitX();
  d.mag_var = 0.0;
  d.mag_norm_var = 0.0;
  if (have_mag) {
    d.mag_reading = static_fix_.mag.mean();
    const double mean_var_uT2 = detector_.mag_noise_var_uT2() / static_fix_.mag.count;
    if (mag_estimated_ && !fits_.hard_iron_handed_over()) {
      observe_hard_iron(d.mag_reading, now_s_, mean_var_uT2);
      // a soft-iron handover has just restarted the stream: this mean is of uncorrected
      // readings, and the span it came from is gone
      d.mag_ok = mag_usable() && !fits_.corrects_soft_iron();
    }
  }
  if (!d.mag_ok) return d;
  const double norm = RefModel::field(r, d.mag_reading).norm();
  // the soft iron's remaining σ turns the field's direction and changes its norm (eq. 5.5)
  const double soft_iron_var = fits_.soft_iron_direction_var();
  d.mag_var = detector_.mag_noise_var_uT2() / (static_fix_.mag.count * norm * norm) +
              settings_.heading_floor_rad * settings_.heading_floor_rad + soft_iron_var;
  const double norm_floor_uT = robust::kFieldNormFloor * norm;
  d.mag_norm_var = 2.0 * detector_.mag_noise_var_uT2() / static_fix_.mag.count + norm_floor_uT * norm_floor_uT +
                   2.0 * soft_iron_var * norm * norm;
  // §4.2: the disturbance gates, against the first fix that served
  d.mag_ok = gates_.strength_passes(norm, mag_norm_ref_uT(), settings_.field_norm_gate, field_norm_slack_uT()) &&
             gates_.dip_passes(correction_ref(), d.accel_reading, d.mag_reading, settings_.dip_gate_rad,
                               dip_slack_rad());
  coverage_.field_fix(!d.mag_ok);
  if (!d.mag_ok) {
    ++counters_.gated_magnetic;
  } else {
    gates_.offer_strength_reference(d.mag_reading);
    gates_.offer_dip_reference(d.accel_reading, d.mag_reading);
  }
  return d;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::static_update(Track& track, const StaticDirections& d,
                                              const Track& start) {
  const bool learn = &track == &static_;  // only static fixes of the static track teach λ
  if (!track.attitude_valid) {
    anchor_attitude(track, d);
    if (learn) coverage_.fix_accepted(now_s_);  // a rest, though no motion came before it
    return;
  }
  const bool use_gravity = track.has_gravity_nav;
  const bool use_mag = d.mag_ok && track.has_mag_nav;
  AdaptiveNoiseScale unused_gravity = gravity_scale_;
  AdaptiveNoiseScale unused_mag = mag_scale_;
  const DirectionFix gravity{d.accel_reading, &track.gravity_nav, ReferenceSensor::accel, d.gravity_var,
                             learn ? &gravity_scale_ : &unused_gravity};
  const DirectionFix field{d.mag_reading, &track.mag_nav, ReferenceSensor::mag, d.mag_var,
                           learn ? &mag_scale_ : &unused_mag};
  // eq. 4.4 and 4.5: the norms, where the errors that change them are estimated
  const NormFix gravity_norm{d.accel_reading, nullptr, ReferenceSensor::accel, settings_.gravity_mps2,
                             d.gravity_norm_var};
  const NormFix field_norm{d.mag_reading, &track.mag_nav, ReferenceSensor::mag, 0.0, d.mag_norm_var};
  const bool gravity_norm_used = use_gravity && accel_estimated_;
  const bool field_norm_used = use_mag && mag_estimated_;
  const bool spans_motion = track.pending.duration_s > 0.0;
  bool accepted = true;
  if (use_gravity && use_mag) {
    if (gravity_norm_used && field_norm_used)
      accepted = segment_update<2, 2>(track, {gravity, field}, start, {gravity_norm, field_norm});
    else if (gravity_norm_used)
      accepted = segment_update<2, 1>(track, {gravity, field}, start, {gravity_norm});
    else if (field_norm_used)
      accepted = segment_update<2, 1>(track, {gravity, field}, start, {field_norm});
    else
      accepted = segment_update<2>(track, {gravity, field}, start);
    if (accepted && learn) {
      ++counters_.gravity_fixes;
      ++counters_.mag_fixes;
    }
  } else if (use_gravity) {
    if (gravity_norm_used)
      accepted = segment_update<1, 1>(track, {gravity}, start, {gravity_norm});
    else
      accepted = segment_update<1>(track, {gravity}, start);
    if (accepted && learn) ++counters_.gravity_fixes;
  } else if (use_mag) {
    if (field_norm_used)
      accepted = segment_update<1, 1>(track, {field}, start, {field_norm});
    else
      accepted = segment_update<1>(track, {field}, start);
    if (accepted && learn) ++counters_.mag_fixes;
  } else {
    propagate_pending(track);
  }
  if (accepted && spans_motion && (use_gravity || use_mag)) ++track.segment_updates;
  if (learn && accepted) coverage_.fix_accepted(now_s_);
  if (learn && !accepted) coverage_.stretch_lost();
  if (!accepted) {
    // A static fix is the most reliable reference there is: when the attitude carried by the
    // gyro disagrees with it beyond the gate, the carried attitude is what gets dropped.
    if (learn) ++counters_.reanchors;
    anchor_attitude(track, d);
  }
  // a reference seen for the first time is anchored where the attitude now stands
  if (!track.has_gravity_nav) {
    track.gravity_nav = NavDirection{track.R_nav_from_body, d.accel_reading};
    track.has_gravity_nav = true;
  }
  if (d.mag_ok && !track.has_mag_nav) {
    // The field's reference direction would carry the attitude's error of this moment, which
    // after a long stretch is large and correlated with θ; taken as exact it would turn into
    // false information about θ at the next fix. The track starts a new navigation frame at
    // this fix instead, where both references are exact by definition (eq. 3.4).
    anchor_attitude(track, d);
  }
}

template <int kParams, int kRefParams>
double RobustCalibrator<kParams, kRefParams>::offset_walk() const {
  // eq. 6.10, with the warming the thermal slope explains taken out (eq. 6.4)
  return offset_walk_.walk_radps_per_sqrt_s(thermal_active_ ? thermal_slope_radps_per_degC_
                                                             : Eigen::Vector3d::Zero().eval());
}

template <int kParams, int kRefParams>
TrackNoise RobustCalibrator<kParams, kRefParams>::track_noise() const {
  TrackNoise noise{offset_walk(), settings_.rate_model_error};
  if (thermal_active_) {
    noise.offset_slope_sigma_radps_per_degC = thermal_.slope_sigma_radps_per_degC();
    noise.temperature_degC = temperature_degC_;
  }
  return noise;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::append_pending(Track& track, const GyroTick* ticks, int count,
                                                           bool defer) const {
  track.append(ticks, count, detector_.gyro_noise_var_radps2(), defer);
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::propagate_pending(Track& track) const {
  track.propagate(now_s_, track_noise());
}

template <int kParams, int kRefParams>
template <int kFixes, int kNorms>
bool RobustCalibrator<kParams, kRefParams>::segment_update(Track& track,
                                                           const std::array<DirectionFix, kFixes>& fixes,
                                                           const Track& start,
                                                           const std::array<NormFix, kNorms>& norms) {
  track.add_process_noise(now_s_, track_noise());
  StretchUpdateOptions<kRefParams> options;
  options.noise = track_noise();
  options.chi2_gate = settings_.chi2_gate;
  options.with_ref = estimates_reference_errors();
  // eq. 3.8: the bootstrap's coarse fixes teach no reference error. And until the static
  // poses span enough directions, the accelerometer's errors are not separable from θ and from
  // each other: a linearised filter would still find information there, so they are
  // considered only.
  for (int i = 0; i < kRefParams; ++i) {
    const bool accel_component = i < RefModel::kHardIronAt || i >= RefModel::kAccelMisalignmentAt;
    options.considered[i] =
        &track == &bootstrap_ || (accel_estimated_ && !fits_.accel_handed_over() && accel_component);
  }
  const StretchUpdateResult result =
      iterated_stretch_update<kParams, kRefParams, kFixes, kNorms>(track, fixes, start.theta, norms, options);
  if (result != StretchUpdateResult::accepted) {
    if (result == StretchUpdateResult::gated) ++counters_.gated_chi2;
    propagate_pending(track);
    return false;
  }
  if (&track == &static_) updates_ += kFixes + kNorms;
  guard_numerics(track);
  return true;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::zero_rate_update(Track& track,
                                                             const reference::BlockStatistics& block) {
  track.add_process_noise(now_s_, track_noise());
  const UpdateOutcome outcome =
      filter::zero_rate_update(track, block.gyro.mean(), block.gyro.count,
                               detector_.gyro_noise_var_radps2(), settings_.chi2_gate * 4.0);
  const bool counted = &track == &static_;
  if (!outcome.applied) {
    if (counted) ++counters_.gated_chi2;
    return;
  }
  if (counted) {
    ++counters_.zero_rate_updates;
    ++updates_;
  }
  guard_numerics(track);
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::guard_numerics(const Track& updated) {
  const auto healthy = [](const Track& t) {
    return t.P.allFinite() && t.theta.allFinite() && (t.P.diagonal().array() >= 0.0).all() &&
           t.R_nav_from_body.allFinite();
  };
  if (healthy(updated)) return;
  ++numerical_resets_;
  spdlog::warn("robust filter: non-finite covariance or state; parameters reset to the prior");
  restart_tracks_from_prior(false);
  restart_stream();
}

template <int kParams, int kRefParams>
FilterCounters RobustCalibrator<kParams, kRefParams>::counters() const {
  FilterCounters c = counters_;
  c.accel_poses = accel_estimated_ ? fits_.poses() : 0;
  c.accel_handed_over = fits_.accel_handed_over();
  c.hard_iron_handed_over = fits_.hard_iron_handed_over();
  c.soft_iron_found = fits_.soft_iron_found();
  c.accel_scale_found = fits_.accel_scale_found();
  c.numerical_resets = numerical_resets_;
  c.offset_walk_radps_per_sqrt_s = offset_walk();
  return c;
}

template <int kParams, int kRefParams>
Calibration RobustCalibrator<kParams, kRefParams>::estimate() const {
  Calibration c;
  c.method = Method::robust;
  c.model = kParams == 3 ? GyroModel::scale : (kParams == 6 ? GyroModel::scale_bias : GyroModel::full);
  c.reference = options_.reference;
  const Track& track = published();
  report_gyro<kParams>(track.theta, track.P.template block<kParams, kParams>(Track::kParamsAt, Track::kParamsAt), c);
  report_thermal(c);
  const SettleRule rule{robust::kObservableFraction};
  for (int i = 0; i < 3; ++i) c.observable[i] = rule.observable(c.scale_sigma[i], settings_.initial_scale_sigma);
  report_references(track, c);
  c.samples = samples_;
  c.updates = updates_;
  c.time_s = samples_ ? now_s_ - first_time_s_ : 0.0;
  return c;
}

template <int kParams, int kRefParams>
Calibration RobustCalibrator<kParams, kRefParams>::calibration() const {
  Calibration c = estimate();
  c.coverage = coverage_.report(now_s_, mag_estimated_);
  assess(c, options_.targets, settle_inputs(c.accel_model), &settle_clock_);
  return c;
}

template <int kParams, int kRefParams>
SettleInputs RobustCalibrator<kParams, kRefParams>::settle_inputs(AccelModel reported) const {
  SettleInputs in;
  const auto prior = [&](ParameterKind kind, double sigma) { in.prior_sigma[static_cast<std::size_t>(kind)] = sigma; };
  prior(ParameterKind::gyro_scale, settings_.initial_scale_sigma);
  prior(ParameterKind::gyro_misalignment, settings_.initial_misalignment_sigma);
  prior(ParameterKind::gyro_offset, settings_.initial_bias_sigma_radps);
  prior(ParameterKind::accel_offset, settings_.initial_accel_bias_sigma_mps2);
  prior(ParameterKind::accel_scale, settings_.initial_accel_scale_sigma);
  prior(ParameterKind::accel_misalignment, settings_.initial_accel_misalignment_sigma);
  prior(ParameterKind::hard_iron, settings_.initial_hard_iron_sigma_uT);
  prior(ParameterKind::soft_iron, settings_.initial_soft_iron_sigma);
  in.observable_fraction = robust::kObservableFraction;
  // the poses the pose fit needs before it hands over (§4.3)
  in.accel_poses_needed = reported == AccelModel::full ? robust::kPosesForAccelFull
                          : reported == AccelModel::scale_bias ? robust::kPosesForAccelScale
                          : reported == AccelModel::bias ? robust::kPosesForAccelBiasHandover
                                                           : 0;
  return in;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::observe_field_coverage(const reference::SensorBlockStats& mag) {
  // the readings' centre: the tracks' hard iron (of corrected readings, as the block's are) once
  // handed over, else the sphere fit's, once it is known to a fifth of the field
  Eigen::Vector3d centre_uT;
  if (fits_.hard_iron_handed_over()) {
    centre_uT = RefModel::hard_iron_uT(full_ref(published().ref));
  } else {
    const double worst_var = fits_.fit_hard_iron_covariance_uT2().diagonal().maxCoeff();
    const double field_uT = fits_.fit_field_uT();
    if (!(field_uT > 0.0) || !(std::sqrt(std::max(worst_var, 0.0)) < 0.2 * field_uT)) return;
    centre_uT = fits_.fit_hard_iron_uT();
  }
  coverage_.field(mag.mean() - centre_uT);
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::report_references(const Track& track, Calibration& c) const {
  c.accel_model = options_.accel_model == AccelModel::bias && fits_.estimates_accel_scale() ? AccelModel::scale_bias
                                                                                            : options_.accel_model;
  c.mag_model = !mag_estimated_ ? MagModel::none
                                 : (fits_.estimates_soft_iron() ? MagModel::soft_iron : options_.mag_model);
  const SettleRule rule{robust::kObservableFraction};
  // covariance and σ of r's components (zero for those the tracks do not carry: not estimated)
  const auto cov_of = [&]([[maybe_unused]] int at, [[maybe_unused]] int other) {
    if constexpr (kRefParams == 0) return 0.0;
    else return at < kRefParams && other < kRefParams ? track.P(kRefAt + at, kRefAt + other) : 0.0;
  };
  const auto sigma_of = [&](int at) { return std::sqrt(std::max(cov_of(at, at), 0.0)); };
  // the pose fit's estimate and σ until it hands over (§7)
  const bool from_fit = accel_estimated_ && !fits_.accel_handed_over();
  const RefModel::Params r = from_fit ? correction_ref() : full_ref(track.ref);
  const auto accel_sigma_of = [&](int at) { return from_fit ? fits_.accel_fit().sigma(at) : sigma_of(at); };
  if (accel_estimated_) {
    AccelCalibration& a = c.accel;
    a.matrix = RefModel::accel_matrix(r);
    if (accel_misalignment_estimated_) {
      for (int k = 0; k < 3; ++k)
        a.matrix_sigma(RefModel::misalignment_row(k), RefModel::misalignment_col(k)) =
            accel_sigma_of(RefModel::kAccelMisalignmentAt + k);
    }
    for (int i = 0; i < 3; ++i) {
      a.bias_mps2[i] = RefModel::accel_bias_mps2(r)[i];
      a.bias_sigma_mps2[i] = accel_sigma_of(RefModel::kAccelBiasAt + i);
      a.scale_sigma[i] = accel_sigma_of(RefModel::kAccelScaleAt + i);
      a.matrix_sigma(i, i) = a.scale_sigma[i];
      a.observable[i] = rule.observable(a.bias_sigma_mps2[i], settings_.initial_accel_bias_sigma_mps2) &&
                        (!accel_scale_estimated_ ||
                         rule.observable(a.scale_sigma[i], settings_.initial_accel_scale_sigma));
    }
  }
  if (!mag_estimated_) return;
  MagCalibration& m = c.mag;
  Eigen::Matrix3d hard_iron_cov_uT2;
  if (fits_.hard_iron_handed_over()) {
    // the tracks carry Sm⁻¹·h (eq. 5.5)
    const Eigen::Matrix3d& sm = fits_.soft_iron();
    Eigen::Matrix3d tracks_cov = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) tracks_cov(i, j) = cov_of(RefModel::kHardIronAt + i, RefModel::kHardIronAt + j);
    const Eigen::Vector3d corrected_hard_iron = RefModel::hard_iron_uT(r);
    m.hard_iron_uT = sm * corrected_hard_iron;
    hard_iron_cov_uT2 = sm * tracks_cov * sm.transpose();
    // h = Sm·h': Sm's own σ adds Σ_j (σ_ij·h'_j)² to row i (eq. 5.5)
    const Eigen::Matrix3d& sm_sigma = fits_.soft_iron_sigma();
    for (int i = 0; i < 3; ++i)
      hard_iron_cov_uT2(i, i) += sm_sigma.row(i).cwiseProduct(corrected_hard_iron.transpose()).squaredNorm();
    m.soft_iron = sm;
    m.soft_iron_sigma = fits_.soft_iron_sigma();
    m.field_uT = mag_norm_ref_uT();
  } else {  // the field fit's, until the field serves as a reference
    m.hard_iron_uT = fits_.fit_hard_iron_uT();
    hard_iron_cov_uT2 = fits_.fit_hard_iron_covariance_uT2();
    m.soft_iron = fits_.fit_soft_iron();
    m.soft_iron_sigma = fits_.fit_soft_iron_sigma();
    m.field_uT = fits_.fit_field_uT();
  }
  for (int i = 0; i < 3; ++i) {
    m.hard_iron_sigma_uT[i] = std::sqrt(std::max(hard_iron_cov_uT2(i, i), 0.0));
    m.observable[i] = rule.observable(m.hard_iron_sigma_uT[i], settings_.initial_hard_iron_sigma_uT) &&
                      (c.mag_model != MagModel::soft_iron ||
                       rule.observable(m.soft_iron_sigma.row(i).maxCoeff(), settings_.initial_soft_iron_sigma));
  }
}

template <int kParams, int kRefParams>
bool RobustCalibrator<kParams, kRefParams>::uses_temperature() const {
  return Model::kHasBias && settings_.initial_offset_thermal_slope_sigma_radps_per_degC > 0.0;
}

template <int kParams, int kRefParams>
Eigen::Vector3d RobustCalibrator<kParams, kRefParams>::thermally_corrected_gyro(const Tick& tick) {
  if (!tick.has_temperature || !uses_temperature()) return tick.gyro_radps;
  if (!thermal_active_) start_thermal(tick.temperature_degC);
  temperature_degC_ = tick.temperature_degC;
  // eq. 6.4: the ticks the filter sees have an offset that does not depend on the temperature
  return tick.gyro_radps - thermal_slope_radps_per_degC_ * (temperature_degC_ - thermal_.reference_degC());
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::start_thermal(double temperature_degC) {
  // T_ref: where the prior's offset holds: the saved state's temperature, or the first reported
  ThermalOffsetFit::Prior prior;
  prior.reference_degC = temperature_degC;
  prior.slope_sigma_radps_per_degC.setConstant(settings_.initial_offset_thermal_slope_sigma_radps_per_degC);
  prior.offset_sigma_radps = settings_.initial_bias_sigma_radps;
  prior.offset_walk_radps_per_sqrt_s = settings_.bias_instability_radps_per_sqrt_s;
  if (thermal_prior_) {
    prior.reference_degC = thermal_prior_->temperature_degC;
    prior.slope_radps_per_degC = thermal_prior_->offset_slope_radps_per_degC;
    prior.slope_sigma_radps_per_degC = thermal_prior_->offset_slope_sigma_radps_per_degC.cwiseMax(1e-7);
  }
  thermal_.reset(prior);
  thermal_slope_radps_per_degC_ = prior.slope_radps_per_degC;
  thermal_active_ = true;
  temperature_degC_ = temperature_degC;
  // the temperature the tracks' process noise counts from: the prior's offset holds at T_ref
  static_.last_process_noise_temperature_degC = prior.reference_degC;
  bootstrap_.last_process_noise_temperature_degC = prior.reference_degC;
  thermal_rest_ = ThermalRest{};
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::add_thermal_rest(const MotionBlock& block) {
  if (!thermal_active_) return;
  // the raw gyro: the block's ticks lost k̂·(T − T_ref) (eq. 6.4)
  const double count = static_cast<double>(block.stats.gyro.count);
  const double warmed_degC = block.temperature_degC - thermal_.reference_degC();
  thermal_rest_.raw_sum_radps += block.stats.gyro.sum + count * warmed_degC * thermal_slope_radps_per_degC_;
  thermal_rest_.count += count;
  thermal_rest_.temperature_sum_degC += count * block.temperature_degC;
  thermal_rest_.duration_s += block.stats.duration_s;
  if (thermal_rest_.duration_s >= robust::kThermalRestSpan_s) close_thermal_rest();
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::close_thermal_rest() {
  if (!thermal_active_ || thermal_rest_.count <= 0.0) return;
  const ThermalRest rest = thermal_rest_;
  thermal_rest_ = ThermalRest{};
  thermal_.add_rest(rest.raw_sum_radps / rest.count, detector_.gyro_noise_var_radps2() / rest.count,
                    rest.temperature_sum_degC / rest.count, now_s_);
  // eq. 6.8: a new k̂ changes what the ticks lose from now on; the tracks' offset moves by the
  // opposite, so that the offset at the current temperature stays where the data put it
  const Eigen::Vector3d slope = thermal_.slope_radps_per_degC();
  const Eigen::Vector3d shift =
      -(slope - thermal_slope_radps_per_degC_) * (temperature_degC_ - thermal_.reference_degC());
  static_.shift_offset(shift);
  bootstrap_.shift_offset(shift);
  thermal_slope_radps_per_degC_ = slope;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::report_thermal(Calibration& c) const {
  if (!thermal_active_) return;
  // eq. 6.9: the offset at the latest temperature, and the slope that carries it to others
  c.bias_radps += thermal_slope_radps_per_degC_ * (temperature_degC_ - thermal_.reference_degC());
  c.has_thermal = true;
  ThermalCalibration& t = c.thermal;
  t.temperature_degC = temperature_degC_;
  t.offset_slope_radps_per_degC = thermal_slope_radps_per_degC_;
  t.offset_slope_sigma_radps_per_degC = thermal_.slope_sigma_radps_per_degC();
  t.rest_min_degC = thermal_.rest_min_degC();
  t.rest_max_degC = thermal_.rest_max_degC();
  const SettleRule rule{robust::kObservableFraction};
  for (int i = 0; i < 3; ++i)
    t.observable[static_cast<std::size_t>(i)] =
        rule.observable(t.offset_slope_sigma_radps_per_degC[i], settings_.initial_offset_thermal_slope_sigma_radps_per_degC);
}

}  // namespace imucal::filter
