#include "imucal/filter/robust_calibrator.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "imucal/math/so3.hpp"
#include "imucal/units.hpp"

namespace imucal::filter {

namespace {
constexpr double kZeroRateFloor_radps = 2e-5;  // residual motion of a resting device
constexpr double kObservableFraction = 0.25;   // σ below this share of the prior: observable
constexpr double kConvergedScaleSigma = 2e-3;
constexpr double kConvergedBiasSigma_radps = 2e-4;
constexpr double kDirectionDof = 2.0;  // a unit-vector observation constrains two angles
constexpr double kFieldNormFloor = 2e-3;         // the same for |m|, relative to the field
// The field becomes a reference once the sphere fit knows the hard iron to this share of the
// field (1σ, worst axis): its direction is then off by at most about that angle (rad).
constexpr double kHardIronHandover = 0.01;
constexpr long kHardIronHandoverSamples = 50;
constexpr double kSphereSampleRate_hz = 20.0;
constexpr double kSphereSpacing = 0.05;      // of the reading's norm
constexpr double kSphereSpacingNoises = 20.0;
constexpr double kGateSigmas = 3.0;  // slack of the disturbance gates for the reference errors
// The accelerometer's errors go to the tracks once the pose fit knows them so well that a
// gravity direction is off by at most this angle (1σ, worst axis; eq. 4.9): then the gyro's
// comparisons no longer rest on the prior.
constexpr double kAccelHandover_rad = 2e-3;

// how far (rad, 1σ) the accelerometer's remaining errors can turn a gravity direction:
// σ_ba/g + σ_ka + σ_ma, each on its worst axis
double accel_direction_sigma_rad(const AccelCalibration& a, double gravity_mps2,
                                 bool with_scale, bool with_misalignment) {
  Eigen::Matrix3d off = a.matrix_sigma;
  off.diagonal().setZero();
  return a.bias_sigma_mps2.maxCoeff() / gravity_mps2 + (with_scale ? a.scale_sigma.maxCoeff() : 0.0) +
         (with_misalignment ? off.maxCoeff() : 0.0);
}
}  // namespace

template <int kParams, int kRefParams>
RobustCalibrator<kParams, kRefParams>::RobustCalibrator(const FilterOptions& options)
    : options_(options), settings_(options.robust) {
  static_.pending_ticks.reserve(kMaxPendingTicks);
  bootstrap_.pending_ticks.reserve(kMaxPendingTicks);
  detector_.set_known_noise(settings_.gyro_noise_radps, settings_.accel_noise_mps2,
                            settings_.mag_noise_uT);
  accel_estimated_ = options.accel_model != AccelModel::none;
  accel_scale_estimated_ =
      options.accel_model == AccelModel::scale_bias || options.accel_model == AccelModel::full;
  accel_misalignment_estimated_ = options.accel_model == AccelModel::full;
  if (accel_misalignment_estimated_ && kRefParams != RefModel::kParams)
    throw std::logic_error("RobustCalibrator: the full accelerometer model needs all of r");
  mag_estimated_ = options.mag_model != MagModel::none && options.reference == Reference::attitude;
  AccelCalibration accel;
  accel.bias_sigma_mps2.setConstant(settings_.initial_accel_bias_sigma_mps2);
  accel.scale_sigma.setConstant(settings_.initial_accel_scale_sigma);
  accel.matrix_sigma.setConstant(settings_.initial_accel_misalignment_sigma);
  MagCalibration mag;
  mag.hard_iron_sigma_uT.setConstant(settings_.initial_hard_iron_sigma_uT);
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
      if (mag_estimated_) {
        t.ref[RefModel::kHardIronAt + i] = mag.hard_iron_uT[i];
        const double s = mag.hard_iron_sigma_uT[i];
        t.P(kRefAt + RefModel::kHardIronAt + i, kRefAt + RefModel::kHardIronAt + i) = s * s;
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
  // The pose fit starts from the same prior. A prior that already knows the accelerometer (a
  // loaded state) needs no fit first.
  if constexpr (kRefParams > 0) {
    RefModel::Params sigma = RefModel::Params::Zero();
    for (int i = 0; i < kRefParams; ++i)
      if (i < RefModel::kHardIronAt || i >= RefModel::kAccelMisalignmentAt)
        sigma[i] = std::sqrt(t.P(kRefAt + i, kRefAt + i));
    accel_fit_.reset(full_ref(t.ref), sigma, settings_.gravity_mps2, settings_.gravity_norm_floor_mps2);
  }
  accel_handed_over_ = accel_estimated_ && accel_direction_sigma_rad(accel, settings_.gravity_mps2, accel_scale_estimated_,
                                                   accel_misalignment_estimated_) <= kAccelHandover_rad;
  // a prior that already knows the hard iron (a loaded state) needs no sphere fit first
  sphere_fit_.reset(settings_.initial_hard_iron_sigma_uT);
  hard_iron_handed_over_ =
      mag_estimated_ && mag.hard_iron_sigma_uT.maxCoeff() <= kHardIronHandover * std::max(mag.field_uT, 1.0);
  handed_hard_iron_uT_ = mag.hard_iron_uT;
  handed_hard_iron_cov_uT2_ = mag.hard_iron_sigma_uT.cwiseProduct(mag.hard_iron_sigma_uT).asDiagonal();
  last_sphere_sample_time_s_ = -1e300;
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
  prior_theta_ = t.theta;
  prior_ref_ = t.ref;
  prior_param_cov_ = t.P.template bottomRightCorner<kState - 3, kState - 3>();
  restart_stream();
  sync_bootstrap();
  bootstrap_active_ = true;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::reset(const Calibration& prior) {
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
  if (prior.mag_model != MagModel::none) {
    mag = prior.mag;
    mag.hard_iron_sigma_uT = mag.hard_iron_sigma_uT.cwiseMax(1e-4);
  }
  set_prior(prior.matrix, prior.bias_radps, prior.scale_sigma.cwiseMax(1e-6),
            prior.bias_sigma_radps.cwiseMax(1e-7), misalignment_sigma, accel, mag);
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::drop_attitude() {
  static_.drop_attitude();
  bootstrap_.drop_attitude();
  has_dip_ref_ = false;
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
  current_.stats = reference::BlockStatistics{};
  current_.tick_count = 0;
  current_.has_mag_fix = false;
  previous_.copy_used(current_);
  has_previous_ = false;
  before_previous_candidate_ = false;
  static_fix_ = StaticFix{};
  zero_rate_ = reference::BlockStatistics{};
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
bool RobustCalibrator<kParams, kRefParams>::mag_usable() const {
  return options_.reference == Reference::attitude && (!mag_estimated_ || hard_iron_handed_over_);
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::observe_hard_iron(const Eigen::Vector3d& mag_uT, double time_s,
                                                 double noise_var_uT2) {
  if (time_s - last_sphere_sample_time_s_ < 1.0 / kSphereSampleRate_hz) return;
  // eq. 5.1 takes m̄ as exact: readings closer together than many times their noise would fit
  // the noise itself (a tiny sphere about a resting reading, with a tiny σ). Only readings
  // that have moved on by kSphereSpacing of the field enter.
  const double spacing_uT =
      std::max(kSphereSpacing * mag_uT.norm(), kSphereSpacingNoises * std::sqrt(noise_var_uT2));
  if (sphere_fit_.count() > 0 && (mag_uT - last_sphere_sample_uT_).norm() < spacing_uT) return;
  last_sphere_sample_time_s_ = time_s;
  last_sphere_sample_uT_ = mag_uT;
  // the detector's noise until it has seen enough blocks may be far too small: the floor keeps
  // the first samples from being taken as exact
  const double floor_uT = kFieldNormFloor * mag_uT.norm();
  sphere_fit_.add(mag_uT, noise_var_uT2 + floor_uT * floor_uT);
  if (sphere_fit_.count() < kHardIronHandoverSamples ||
      sphere_fit_.worst_sigma_uT() > kHardIronHandover * sphere_fit_.field_uT())
    return;
  // The fit's estimate and covariance become the tracks' prior of h: the field has not served
  // as a reference so far, so h is uncorrelated with everything else there (eq. 5.3).
  if constexpr (kRefParams > 0) {
    for (Track* track : {&static_, &bootstrap_}) {
      track->ref.template segment<3>(RefModel::kHardIronAt) = sphere_fit_.hard_iron_uT();
      const int at = kRefAt + RefModel::kHardIronAt;
      track->P.template middleRows<3>(at).setZero();
      track->P.template middleCols<3>(at).setZero();
      track->P.template block<3, 3>(at, at) = sphere_fit_.hard_iron_covariance_uT2();
    }
  }
  handed_hard_iron_uT_ = sphere_fit_.hard_iron_uT();
  handed_hard_iron_cov_uT2_ = sphere_fit_.hard_iron_covariance_uT2();
  hard_iron_handed_over_ = true;
}

template <int kParams, int kRefParams>
typename ReferenceErrorModel::Params RobustCalibrator<kParams, kRefParams>::correction_ref() const {
  RefModel::Params r = full_ref(published().ref);
  if (accel_estimated_ && !accel_handed_over_) {
    const RefModel::Params& fit = accel_fit_.estimate();
    r.template segment<6>(RefModel::kAccelBiasAt) = fit.template segment<6>(RefModel::kAccelBiasAt);
    r.template segment<3>(RefModel::kAccelMisalignmentAt) =
        fit.template segment<3>(RefModel::kAccelMisalignmentAt);
  }
  return r;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::observe_accel_pose(const Eigen::Vector3d& mean_reading_mps2,
                                                               double mean_noise_var_mps4) {
  accel_fit_.add(mean_reading_mps2, mean_noise_var_mps4);
  const int needed = accel_misalignment_estimated_
                         ? kPosesForAccelFull
                         : (accel_scale_estimated_ ? kPosesForAccelScale : kPosesForAccelBias);
  if (static_cast<int>(poses_.count()) < needed) return;
  AccelCalibration fitted;
  for (int i = 0; i < 3; ++i) {
    fitted.bias_sigma_mps2[i] = accel_fit_.sigma(RefModel::kAccelBiasAt + i);
    fitted.scale_sigma[i] = accel_fit_.sigma(RefModel::kAccelScaleAt + i);
  }
  for (int k = 0; k < 3; ++k)
    fitted.matrix_sigma(RefModel::misalignment_row(k), RefModel::misalignment_col(k)) =
        accel_fit_.sigma(RefModel::kAccelMisalignmentAt + k);
  if (accel_direction_sigma_rad(fitted, settings_.gravity_mps2, accel_scale_estimated_,
                                accel_misalignment_estimated_) > kAccelHandover_rad)
    return;
  accel_handed_over_ = true;
  restart_tracks_from_prior(true);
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
    if (accel_estimated_ && accel_handed_over_) {
      replace(RefModel::kAccelBiasAt, 6, accel_fit_.estimate(), accel_fit_.covariance());
      replace(RefModel::kAccelMisalignmentAt, 3, accel_fit_.estimate(), accel_fit_.covariance());
    }
    if (mag_estimated_ && hard_iron_handed_over_) {
      RefModel::Params h = RefModel::Params::Zero();
      AccelPoseFit::Covariance cov = AccelPoseFit::Covariance::Zero();
      h.template segment<3>(RefModel::kHardIronAt) = handed_hard_iron_uT_;
      cov.template block<3, 3>(RefModel::kHardIronAt, RefModel::kHardIronAt) = handed_hard_iron_cov_uT2_;
      replace(RefModel::kHardIronAt, 3, h, cov);
    }
  }
  static_.segment_updates = 0;
  static_.last_process_noise_time_s = now_s_;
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
    if (!accel_handed_over_) var = accel_fit_.covariance().diagonal();
    const double bias_var = var.template segment<3>(RefModel::kAccelBiasAt).maxCoeff();
    const double scale_var = var.template segment<3>(RefModel::kAccelScaleAt).maxCoeff();
    const double misalignment_var = var.template segment<3>(RefModel::kAccelMisalignmentAt).maxCoeff();
    return kGateSigmas * (std::sqrt(bias_var) + settings_.gravity_mps2 * (std::sqrt(scale_var) +
                                                                          std::sqrt(misalignment_var)));
  }
}

template <int kParams, int kRefParams>
double RobustCalibrator<kParams, kRefParams>::field_norm_slack_uT() const {
  if constexpr (kRefParams == 0) {
    return 0.0;
  } else {
    if (!mag_estimated_) return 0.0;
    const auto d = published().P.diagonal().template segment<3>(kRefAt + RefModel::kHardIronAt);
    return kGateSigmas * std::sqrt(2.0 * d.maxCoeff());  // both norms move with h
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
  return has_mag_norm_ref_ ? RefModel::field(full_ref(published().ref), mag_norm_ref_reading_).norm() : 0.0;
}

template <int kParams, int kRefParams>
double RobustCalibrator<kParams, kRefParams>::dip_angle_rad(const Eigen::Vector3d& accel_reading,
                                                const Eigen::Vector3d& mag_reading) const {
  const RefModel::Params r = correction_ref();
  const Eigen::Vector3d u_gravity = RefModel::specific_force(r, accel_reading).normalized();
  const Eigen::Vector3d u_mag = RefModel::field(r, mag_reading).normalized();
  return std::acos(std::clamp(u_gravity.dot(u_mag), -1.0, 1.0));
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::step(const Tick& tick) {
  if (samples_ == 0) {
    first_time_s_ = tick.time_s - tick.dt_s;
    static_.last_process_noise_time_s = first_time_s_;
    bootstrap_.last_process_noise_time_s = first_time_s_;
  }
  ++samples_;
  now_s_ = tick.time_s;
  if (tick.gap_before && samples_ > 1) {
    ++counters_.gaps;
    restart_stream();
  }

  const double gyro_var = detector_.gyro_noise_var_radps2();
  const Eigen::Vector3d rate = Model::rate(published().theta, tick.gyro_radps);

  // filter 1: random walk of the calibrated rate
  const double q = settings_.rate_process_radps * settings_.rate_process_radps;
  rate_var_ += q;
  const double gain = rate_var_ / (rate_var_ + gyro_var);
  rate_ += gain * (rate - rate_);
  rate_var_ *= (1.0 - gain);

  current_.ticks[current_.tick_count++] = GyroTick{tick.gyro_radps, tick.dt_s};
  current_.stats.gyro.add(tick.gyro_radps);
  current_.stats.duration_s += tick.dt_s;
  if (tick.accel_fresh) current_.stats.accel.add(tick.accel_mps2);
  if (tick.mag_fresh && options_.reference == Reference::attitude) {
    current_.stats.mag.add(tick.mag_uT);
    // a value repeated exactly is the sensor holding its last sample, not a new one
    const bool held = tick.mag_uT == last_mag_uT_;
    last_mag_uT_ = tick.mag_uT;
    if (!held && mag_estimated_ && !hard_iron_handed_over_)
      observe_hard_iron(tick.mag_uT, tick.time_s, detector_.mag_noise_var_uT2());
    // the bootstrap needs only coarse fixes: a few per second keep its iterate in the basin
    constexpr double kBootstrapFixRate_hz = 5.0;
    const double fix_rate_hz = std::min(settings_.mag_fix_rate_hz, kBootstrapFixRate_hz);
    if (!held && bootstrap_active_ && mag_usable() &&
        tick.time_s - last_mag_fix_time_s_ >= 1.0 / fix_rate_hz) {
      current_.mag_fix_ticks = current_.tick_count;
      current_.mag_fix_measured_uT = tick.mag_uT;
      current_.mag_fix_rate_radps = rate;
      current_.mag_fix_age_s = tick.mag_age_s;
      current_.has_mag_fix = true;
    }
  }
  if (current_.stats.duration_s >= kBlockDuration_s || current_.tick_count == kMaxBlockTicks)
    close_block();
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::close_block() {
  detector_.observe(current_.stats);
  const Eigen::Vector3d mean_rate = Model::rate(published().theta, current_.stats.gyro.mean());
  const double force_norm_mps2 =
      RefModel::specific_force(correction_ref(), current_.stats.accel.mean()).norm();
  current_.candidate =
      detector_.is_candidate(current_.stats, mean_rate, offset_sigma_radps(), force_norm_mps2,
                             settings_.gravity_mps2, gravity_slack_mps2());
  if (has_previous_) {
    const bool is_static = before_previous_candidate_ && previous_.candidate && current_.candidate;
    before_previous_candidate_ = previous_.candidate;
    commit(previous_, is_static);
  }
  previous_.copy_used(current_);
  has_previous_ = true;
  current_.stats = reference::BlockStatistics{};
  current_.tick_count = 0;
  current_.mag_fix_ticks = 0;
  current_.has_mag_fix = false;
  current_.candidate = false;
}

template <int kParams, int kRefParams>
bool RobustCalibrator<kParams, kRefParams>::bootstrap_wanted() const {
  // Coarse updates from short stretches while the scale is still uncertain; afterwards the
  // static-to-static comparison alone keeps the iterate in its basin.
  constexpr double kBootstrapScaleSigma = 3e-3;
  return worst_scale_sigma(static_) > kBootstrapScaleSigma;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::commit(Block& block, bool is_static) {
  if (is_static) {
    ++counters_.static_blocks;
    detector_.confirm_static(block.stats);
    // zero-rate updates over a few blocks at once: the same information, a tenth of the updates
    zero_rate_.gyro.sum += block.stats.gyro.sum;
    zero_rate_.gyro.count += block.stats.gyro.count;
    zero_rate_.duration_s += block.stats.duration_s;
    if (zero_rate_.duration_s >= kZeroRateSpan_s) flush_zero_rate();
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
  flush_zero_rate();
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
bool RobustCalibrator<kParams, kRefParams>::bootstrap_brief_stop_fix(const Block& block) {
  // Without a magnetometer the bootstrap has only gravity: at a brief stop in the motion (low
  // rate, |a| ≈ g) the specific force is gravity up to the hand's linear acceleration, a tilt
  // error of a few degrees — coarse, but enough to keep the static track's iterate in its basin.
  constexpr double kBriefStopRate_radps = 0.3;
  constexpr double kBriefStopGravity_mps2 = 0.3;
  constexpr double kBriefStopTilt_rad = 0.05;
  Track& t = bootstrap_;
  if (mag_usable() || !t.attitude_valid || !t.has_gravity_nav || block.stats.accel.count == 0)
    return false;
  const Eigen::Vector3d a = block.stats.accel.mean();
  const double excess_mps2 =
      std::abs(RefModel::specific_force(full_ref(t.ref), a).norm() - settings_.gravity_mps2);
  if (excess_mps2 > kBriefStopGravity_mps2 + gravity_slack_mps2() ||
      Model::rate(t.theta, block.stats.gyro.mean()).norm() > kBriefStopRate_radps)
    return false;
  append_pending(t, block.ticks.data(), block.tick_count);
  const double tilt_rad = excess_mps2 / settings_.gravity_mps2;
  const double var = kBriefStopTilt_rad * kBriefStopTilt_rad + tilt_rad * tilt_rad;
  const std::array<DirectionFix, 1> fixes{
      DirectionFix{a, &t.gravity_nav, Sensor::accel, var, &brief_stop_scale_}};
  segment_update<1>(t, fixes, t);
  return true;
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
void RobustCalibrator<kParams, kRefParams>::bootstrap_motion_fixes(Block& block) {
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
  const double norm_ref = mag_norm_ref_uT();
  if (has_mag_norm_ref_ &&
      std::abs(norm - norm_ref) > settings_.field_norm_gate * norm_ref + field_norm_slack_uT()) {
    ++counters_.gated_magnetic;
  } else if (norm > 0.0) {
    if (!t.has_mag_nav) {
      propagate_pending(t);
      t.mag_nav = NavDirection{t.R_nav_from_body * age_rotation, reading};
      t.has_mag_nav = true;
      if (!has_mag_norm_ref_) {
        mag_norm_ref_reading_ = reading;
        has_mag_norm_ref_ = true;
      }
    } else {
      const double timing_rad = block.mag_fix_rate_radps.norm() * settings_.mag_timing_s;
      const double var = detector_.mag_noise_var_uT2() / (norm * norm) +
                         settings_.heading_floor_rad * settings_.heading_floor_rad +
                         timing_rad * timing_rad;
      const std::array<DirectionFix, 1> fixes{DirectionFix{
          reading, &t.mag_nav, Sensor::mag, var, &motion_mag_scale_, age_rotation}};
      if (segment_update<1>(t, fixes, t)) ++counters_.mag_fixes;
    }
    last_mag_fix_time_s_ = now_s_;
  }
  append_pending(t, block.ticks.data() + block.mag_fix_ticks,
                 block.tick_count - block.mag_fix_ticks);
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::emit_static_fixes() {
  const bool have_accel = static_fix_.accel.count > 0;
  const bool have_mag = static_fix_.mag.count > 0 && options_.reference == Reference::attitude;
  if (!have_accel) return;
  last_static_fix_time_s_ = now_s_;

  StaticDirections d;
  const RefModel::Params r = correction_ref();
  d.accel_reading = static_fix_.accel.mean();
  const Eigen::Vector3d f = RefModel::specific_force(r, d.accel_reading);
  poses_.observe(f.normalized());
  const double accel_var = detector_.accel_noise_var_mps4();
  // eq. 4.8: the pose fit, before anything else uses this fix: a handover restarts the tracks,
  // and this fix then anchors them
  if (accel_estimated_ && !accel_handed_over_)
    observe_accel_pose(d.accel_reading, accel_var / static_fix_.accel.count);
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
    if (mag_estimated_ && !hard_iron_handed_over_) {
      observe_hard_iron(d.mag_reading, now_s_, mean_var_uT2);
      d.mag_ok = mag_usable();
    }
  }
  if (d.mag_ok) {
    const double norm = RefModel::field(r, d.mag_reading).norm();
    d.mag_var = detector_.mag_noise_var_uT2() / (static_fix_.mag.count * norm * norm) +
                settings_.heading_floor_rad * settings_.heading_floor_rad;
    const double norm_floor_uT = kFieldNormFloor * norm;
    d.mag_norm_var = 2.0 * detector_.mag_noise_var_uT2() / static_fix_.mag.count +
                     norm_floor_uT * norm_floor_uT;
    const double norm_ref = mag_norm_ref_uT();
    if (has_mag_norm_ref_ &&
        std::abs(norm - norm_ref) > settings_.field_norm_gate * norm_ref + field_norm_slack_uT())
      d.mag_ok = false;
    if (has_dip_ref_ &&
        std::abs(dip_angle_rad(d.accel_reading, d.mag_reading) -
                 dip_angle_rad(dip_ref_accel_reading_, dip_ref_mag_reading_)) >
            settings_.dip_gate_rad + dip_slack_rad())
      d.mag_ok = false;
    if (!d.mag_ok) {
      ++counters_.gated_magnetic;
    } else {
      if (!has_mag_norm_ref_) {
        mag_norm_ref_reading_ = d.mag_reading;
        has_mag_norm_ref_ = true;
      }
      if (!has_dip_ref_) {
        dip_ref_accel_reading_ = d.accel_reading;
        dip_ref_mag_reading_ = d.mag_reading;
        has_dip_ref_ = true;
      }
    }
  }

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
void RobustCalibrator<kParams, kRefParams>::static_update(Track& track, const StaticDirections& d,
                                              const Track& start) {
  if (!track.attitude_valid) {
    anchor_attitude(track, d);
    return;
  }
  const bool use_gravity = track.has_gravity_nav;
  const bool use_mag = d.mag_ok && track.has_mag_nav;
  const bool learn = &track == &static_;  // only static fixes of the static track teach λ
  AdaptiveNoiseScale unused_gravity = gravity_scale_;
  AdaptiveNoiseScale unused_mag = mag_scale_;
  const DirectionFix gravity{d.accel_reading, &track.gravity_nav, Sensor::accel, d.gravity_var,
                             learn ? &gravity_scale_ : &unused_gravity};
  const DirectionFix field{d.mag_reading, &track.mag_nav, Sensor::mag, d.mag_var,
                           learn ? &mag_scale_ : &unused_mag};
  // eq. 4.4 and 4.5: the norms, where the errors that change them are estimated
  const NormFix gravity_norm{d.accel_reading, nullptr, Sensor::accel, settings_.gravity_mps2,
                             d.gravity_norm_var};
  const NormFix field_norm{d.mag_reading, &track.mag_nav, Sensor::mag, 0.0, d.mag_norm_var};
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
void RobustCalibrator<kParams, kRefParams>::append_pending(Track& track, const GyroTick* ticks, int count,
                                               bool defer) const {
  if (!track.attitude_valid) return;
  if (defer && track.pending_ticks.empty()) track.pending_deferred = true;
  if (!defer) ensure_integrated(track);
  const double gyro_var = detector_.gyro_noise_var_radps2();
  for (int i = 0; i < count; ++i) {
    if (track.pending_ticks.size() >= kMaxPendingTicks) {
      // too long to keep: from here on only the running preintegration is left
      ensure_integrated(track);
      track.pending_overflow = true;
    }
    if (track.pending_deferred)
      track.pending.accumulate(track.theta, ticks[i].gyro_radps, ticks[i].dt_s, gyro_var);
    else
      track.pending.integrate(track.theta, ticks[i].gyro_radps, ticks[i].dt_s, gyro_var);
    if (!track.pending_overflow) track.pending_ticks.push_back(ticks[i]);
  }
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::ensure_integrated(Track& track) const {
  if (!track.pending_deferred) return;
  Preintegration full;
  track.pending_deferred = false;  // integrate_pending reads the ticks, not the running state
  integrate_pending(track, track.theta, full);
  track.pending.delta_R = full.delta_R;
  track.pending.start_frame_jacobian = full.start_frame_jacobian;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::integrate_pending(const Track& track,
                                                  const typename Model::Params& theta,
                                                  Preintegration& out) const {
  if (track.pending_overflow) {
    // first-order correction of the running preintegration
    out = track.pending;
    out.move_first_order(track.pending.jacobian() * (theta - track.theta));
    return;
  }
  out.reset();
  for (const GyroTick& t : track.pending_ticks) out.integrate(theta, t.gyro_radps, t.dt_s, 0.0);
  out.noise_var_rad2 = track.pending.noise_var_rad2;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::add_parameter_process_noise(Track& track) const {
  const double elapsed_s = now_s_ - track.last_process_noise_time_s;
  track.last_process_noise_time_s = now_s_;
  if constexpr (Model::kHasBias) {
    if (elapsed_s > 0.0) {
      const double q = settings_.bias_instability_radps_per_sqrt_s;
      for (int i = 0; i < 3; ++i)
        track.P(3 + Model::kBiasIndex + i, 3 + Model::kBiasIndex + i) += q * q * elapsed_s;
    }
  }
}

template <int kParams, int kRefParams>
double RobustCalibrator<kParams, kRefParams>::stretch_noise_var_rad2(const Track& track) const {
  // gyro white noise, plus the model error that grows with the angle turned (systematic, so it
  // adds up linearly rather than as a random walk)
  const double model_rad = settings_.rate_model_error * track.pending.rotation_rad;
  return track.pending.noise_var_rad2 + model_rad * model_rad;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::propagate_pending(Track& track) {
  add_parameter_process_noise(track);
  ensure_integrated(track);
  const Preintegration& pending = track.pending;
  if (track.attitude_valid && pending.duration_s > 0.0) {
    // δφ⁺ = ΔRᵀ δφ + J δθ + noise: F P Fᵀ with F = [ΔRᵀ J; 0 I]
    Eigen::Matrix<double, 3, kState> attitude_row;
    attitude_row << pending.delta_R.transpose(), pending.jacobian(),
        Eigen::Matrix<double, 3, kRefParams>::Zero();
    track.P = map_attitude_rows<kState>(track.P, attitude_row);
    track.P.template topLeftCorner<3, 3>().diagonal().array() += stretch_noise_var_rad2(track);
    track.R_nav_from_body = so3::orthonormalize(track.R_nav_from_body * pending.delta_R);
  }
  track.clear_pending();
}

template <int kParams, int kRefParams>
Eigen::Vector3d RobustCalibrator<kParams, kRefParams>::corrected(Sensor sensor, const RefModel::Params& r,
                                                     const Eigen::Vector3d& reading,
                                                     RefModel::Jacobian* jacobian) const {
  if (sensor == Sensor::accel) {
    if (jacobian) *jacobian = RefModel::specific_force_jacobian(r, reading);
    return RefModel::specific_force(r, reading);
  }
  if (jacobian) *jacobian = RefModel::field_jacobian();
  return RefModel::field(r, reading);
}

template <int kParams, int kRefParams>
Eigen::Vector3d RobustCalibrator<kParams, kRefParams>::reference_direction(const NavDirection& reference,
                                                               Sensor sensor, const RefModel::Params& r,
                                                               RefModel::Jacobian* jacobian) const {
  // eq. 3.4: v(r) = R_anchor · x(r)/|x(r)|
  RefModel::Jacobian dx;
  const Eigen::Vector3d x = corrected(sensor, r, reference.reading, jacobian ? &dx : nullptr);
  if (jacobian) *jacobian = reference.R_nav_from_anchor * RefModel::direction_jacobian(x, dx);
  return reference.R_nav_from_anchor * x.normalized();
}

template <int kParams, int kRefParams>
template <int kFixes, int kNorms>
bool RobustCalibrator<kParams, kRefParams>::segment_update(Track& track,
                                               const std::array<DirectionFix, kFixes>& fixes,
                                               const Track& start,
                                               const std::array<NormFix, kNorms>& norms) {
  add_parameter_process_noise(track);
  // Augmented error ξ = [δφ at the stretch's start (3), δθ, δr, n: gyro noise on the end
  // attitude (3)] (eq. 3.1)
  constexpr int kAug = kState + 3;
  constexpr int kMeas = 3 * kFixes + kNorms;
  using AugVector = StateVector<kAug>;
  Covariance<kAug> P0 = Covariance<kAug>::Zero();
  P0.template topLeftCorner<kState, kState>() = track.P;
  P0.template bottomRightCorner<3, 3>() =
      Eigen::Matrix3d::Identity() * std::max(stretch_noise_var_rad2(track), 1e-18);
  Covariance<kMeas> R = Covariance<kMeas>::Zero();
  for (int k = 0; k < kFixes; ++k)
    R.template block<3, 3>(3 * k, 3 * k) =
        Eigen::Matrix3d::Identity() * (fixes[k].variance * fixes[k].scale->lambda);
  for (int k = 0; k < kNorms; ++k) R(3 * kFixes + k, 3 * kFixes + k) = norms[k].variance;
  const bool with_ref = estimates_reference_errors();

  AugVector xi = AugVector::Zero();
  xi.template segment<kParams>(3) = start.theta - track.theta;
  // Converged once an iterate moves every component by less than this share of its prior σ:
  // Gauss–Newton converges quadratically here, so the next step would be smaller still, far
  // below anything the covariance can resolve. (Components with no prior variance never move.)
  constexpr double kConvergedStep_sigma = 1e-4;
  const AugVector inverse_prior_sigma = P0.diagonal().unaryExpr(
      [](double var) { return var > 0.0 ? 1.0 / std::sqrt(var) : 0.0; });
  // The stretch at an iterate θ_i: integrated afresh only when θ_i has moved so far from the
  // last integration that the first-order form ΔR(θ_i) ≈ ΔR(θ_ref)·Exp(J·(θ_i − θ_ref)) would
  // be off by more than a negligible share of any fix's noise (second order in that angle).
  constexpr double kRelinearise_rad = 1e-3;
  Preintegration reference = track.pending;
  typename Model::Params theta_ref = track.theta;
  if (track.pending_deferred) {
    integrate_pending(track, start.theta, reference);
    theta_ref = start.theta;
  }
  const auto preintegrate_at = [&](const typename Model::Params& theta_i, Preintegration& out) {
    const Eigen::Vector3d correction = reference.jacobian() * (theta_i - theta_ref);
    if (correction.norm() > kRelinearise_rad) {
      integrate_pending(track, theta_i, reference);
      theta_ref = theta_i;
      out = reference;
      return;
    }
    out = reference;
    out.move_first_order(correction);
  };
  Preintegration pre;
  MeasurementMatrix<kMeas, kAug> H;
  StateVector<kMeas> residual;
  Eigen::Matrix<double, kAug, kMeas> PHt;
  Eigen::Matrix<double, kAug, kMeas> K;
  // the end attitude at iterate ξ: R·Exp(δφ0)·ΔR(θ + δθ)·Exp(n)
  const auto end_attitude = [&](const AugVector& x, const Preintegration& p) -> Eigen::Matrix3d {
    return track.R_nav_from_body * so3::exp(x.template head<3>()) * p.delta_R *
           so3::exp(x.template tail<3>());
  };
  H.setZero();
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    // The stretch with the current iterate of θ (Gauss–Newton on the fix).
    preintegrate_at(track.theta + xi.template segment<kParams>(3), pre);
    const Eigen::Matrix3d R_end = end_attitude(xi, pre);
    const Eigen::Matrix<double, 3, kParams> jacobian = pre.jacobian();
    const RefModel::Params r_i = full_ref(track.ref + xi.template segment<kRefParams>(kRefAt));
    for (int k = 0; k < kFixes; ++k) {
      // eq. 3.5: u = Exp(−δφ_end)·R_endᵀ v ≈ û + [û]× δφ_end, δφ_end = ΔRᵀ δφ0 + J δθ + n
      const DirectionFix& fix = fixes[k];
      RefModel::Jacobian dv, dx;
      const Eigen::Vector3d v =
          reference_direction(*fix.reference, fix.sensor, r_i, with_ref ? &dv : nullptr);
      const Eigen::Vector3d x =
          fix.rotation * corrected(fix.sensor, r_i, fix.reading, with_ref ? &dx : nullptr);
      const Eigen::Vector3d measured = x.normalized();
      const Eigen::Vector3d predicted = R_end.transpose() * v;
      const Eigen::Matrix3d skew = so3::skew(predicted);
      H.template block<3, 3>(3 * k, 0) = skew * pre.delta_R.transpose();
      H.template block<3, kParams>(3 * k, 3) = skew * jacobian;
      if constexpr (kRefParams > 0) {
        if (with_ref) {  // eq. 3.6: both the reading and its reference move with r
          H.template block<3, kRefParams>(3 * k, kRefAt) =
              (R_end.transpose() * dv - RefModel::direction_jacobian(x, fix.rotation * dx))
                  .template leftCols<kRefParams>();
        }
      }
      H.template block<3, 3>(3 * k, kState) = skew;
      residual.template segment<3>(3 * k) = measured - predicted;
    }
    if constexpr (kRefParams > 0) {
      for (int k = 0; k < kNorms; ++k) {
        // eq. 4.4 (|f| = g) and eq. 4.5 (|m| = |m at the anchor|)
        const NormFix& fix = norms[k];
        RefModel::Jacobian dx;
        const Eigen::Vector3d x = corrected(fix.sensor, r_i, fix.reading, &dx);
        double value = x.norm();
        Eigen::Matrix<double, 1, RefModel::kParams> row = x.normalized().transpose() * dx;
        if (fix.anchor) {
          RefModel::Jacobian dx0;
          const Eigen::Vector3d x0 = corrected(fix.sensor, r_i, fix.anchor->reading, &dx0);
          value -= x0.norm();
          row -= x0.normalized().transpose() * dx0;
        }
        H.template block<1, kRefParams>(3 * kFixes + k, kRefAt) = row.template leftCols<kRefParams>();
        residual[3 * kFixes + k] = fix.target - value;
      }
    }
    PHt = P0.lazyProduct(H.transpose());
    const Covariance<kMeas> S = H.lazyProduct(PHt) + R;
    const std::optional<Covariance<kMeas>> S_inverse = spd_inverse<kMeas>(S);
    if (!S_inverse) {
      propagate_pending(track);
      return false;
    }
    if (iteration == 0) {
      // the innovation against the prior, linearised at the starting iterate
      const StateVector<kMeas> innovation = residual + H * xi;
      const double nis = innovation.dot(*S_inverse * innovation);  // once per fix
      constexpr double kNormsPerFix = static_cast<double>(kNorms) / kFixes;
      for (int k = 0; k < kFixes; ++k)
        fixes[k].scale->observe(nis / kFixes, kDirectionDof + kNormsPerFix, settings_.chi2_gate);
      if (!(nis <= settings_.chi2_gate * (kFixes + 0.5 * kNorms))) {
        ++counters_.gated_chi2;
        propagate_pending(track);
        return false;
      }
    }
    K = PHt.lazyProduct(*S_inverse);
    // Schmidt's consider update (eq. 3.8): a state whose uncertainty is in S, but which this
    // update does not move. The bootstrap's coarse fixes teach no reference error. And until
    // the static poses span enough directions, the accelerometer's errors are not separable
    // from θ and from each other: a linearised filter would still find information there, so
    // they are considered only.
    if constexpr (kRefParams > 0) {
      if (&track == &bootstrap_) K.template middleRows<kRefParams>(kRefAt).setZero();
      else if (accel_estimated_ && !accel_handed_over_) {
        K.template middleRows<6>(kRefAt + RefModel::kAccelBiasAt).setZero();
        if constexpr (kRefParams == RefModel::kParams)
          K.template middleRows<3>(kRefAt + RefModel::kAccelMisalignmentAt).setZero();
      }
    }

    // ξ_{i+1} = K (r_i + H_i ξ_i): the iterated-EKF step from the prior
    const AugVector next = K * (residual + H * xi);
    const double step_in_sigmas =
        (next - xi).cwiseProduct(inverse_prior_sigma).cwiseAbs().maxCoeff();
    xi = next;
    if (iteration > 0 && step_in_sigmas < kConvergedStep_sigma) break;
  }
  // geometry at the converged iterate
  const typename Model::Params theta_new = track.theta + xi.template segment<kParams>(3);
  track.ref += xi.template segment<kRefParams>(kRefAt);
  preintegrate_at(theta_new, pre);
  const Eigen::Matrix3d R_end = end_attitude(xi, pre);

  // Joseph form (eq. 7), with the gain and linearisation of the last iterate
  const Covariance<kAug> P_aug = joseph_covariance<kAug, kMeas>(P0, PHt, K, H, R);
  // back to [δφ at the end, δθ]: δφ_end = ΔRᵀ δφ0 + J δθ + n
  Eigen::Matrix<double, 3, kAug> end_attitude_row;
  end_attitude_row << pre.delta_R.transpose(), pre.jacobian(),
      Eigen::Matrix<double, 3, kRefParams>::Zero(), Eigen::Matrix3d::Identity();
  const Covariance<kState> P_end = map_attitude_rows<kState>(P_aug, end_attitude_row);
  track.P = 0.5 * (P_end + P_end.transpose());
  track.theta = theta_new;
  track.R_nav_from_body = so3::orthonormalize(R_end);
  track.clear_pending();
  if (&track == &static_) updates_ += kFixes + kNorms;
  guard_numerics();
  return true;
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::zero_rate_update(Track& track,
                                                 const reference::BlockStatistics& block) {
  add_parameter_process_noise(track);
  const Eigen::Vector3d m = block.gyro.mean();
  // At rest the gyro reads its offset: m̄ = b + noise, exactly linear. (Written as 0 = W·m̄ − W·b
  // instead, the update would pull W towards 0, since the noise of m̄ then scales with W.)
  MeasurementMatrix<3, kState> H = MeasurementMatrix<3, kState>::Zero();
  H.template middleCols<kParams>(3) = Model::bias_jacobian();
  const StateVector<3> innovation = m - Model::bias(track.theta);
  const double var = detector_.gyro_noise_var_radps2() / block.gyro.count +
                     kZeroRateFloor_radps * kZeroRateFloor_radps;
  const Covariance<3> R = Covariance<3>::Identity() * var;
  StateVector<kState> error = StateVector<kState>::Zero();
  const UpdateOutcome outcome =
      joseph_update<kState, 3>(error, track.P, innovation, H, R, settings_.chi2_gate * 4.0);
  const bool counted = &track == &static_;
  if (!outcome.applied) {
    if (counted) ++counters_.gated_chi2;
    return;
  }
  if (track.attitude_valid)
    track.R_nav_from_body = track.R_nav_from_body * so3::exp(error.template head<3>());
  track.theta += error.template segment<kParams>(3);
  track.ref += error.template segment<kRefParams>(kRefAt);
  if (counted) {
    ++counters_.zero_rate_updates;
    ++updates_;
  }
  guard_numerics();
}

template <int kParams, int kRefParams>
void RobustCalibrator<kParams, kRefParams>::guard_numerics() {
  const auto healthy = [](const Track& t) {
    return t.P.allFinite() && t.theta.allFinite() && (t.P.diagonal().array() >= 0.0).all() &&
           t.R_nav_from_body.allFinite();
  };
  if (healthy(static_) && healthy(bootstrap_)) return;
  ++numerical_resets_;
  spdlog::warn("robust filter: non-finite covariance or state; parameters reset to the prior");
  restart_tracks_from_prior(false);
  restart_stream();
}

template <int kParams, int kRefParams>
FilterCounters RobustCalibrator<kParams, kRefParams>::counters() const {
  FilterCounters c = counters_;
  c.accel_poses = accel_estimated_ ? poses_.count() : 0;
  c.accel_handed_over = accel_handed_over_;
  c.hard_iron_handed_over = hard_iron_handed_over_;
  c.numerical_resets = numerical_resets_;
  return c;
}

template <int kParams, int kRefParams>
Calibration RobustCalibrator<kParams, kRefParams>::calibration() const {
  Calibration c;
  c.method = Method::robust;
  c.model = kParams == 3 ? GyroModel::scale : (kParams == 6 ? GyroModel::scale_bias : GyroModel::full);
  c.reference = options_.reference;
  const Track& track = published();
  const Eigen::Matrix3d W = Model::inverse_scale(track.theta);
  const Eigen::Matrix3d H = W.inverse();
  const Eigen::Vector3d bias = Model::bias(track.theta);
  c.matrix = H;
  c.bias_radps = bias;

  // Linear map from δθ to [vec(H) row-major (9), b (3)]: dH = −H dW H, db = db.
  Eigen::Matrix<double, 12, kParams> G = Eigen::Matrix<double, 12, kParams>::Zero();
  for (int p = 0; p < kParams; ++p) {
    typename Model::Params e = Model::Params::Zero();
    e[p] = 1.0;
    const Eigen::Matrix3d dW = Model::inverse_scale(e);
    const Eigen::Matrix3d dH = -H * dW * H;
    const Eigen::Vector3d db = Model::bias(e);
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) G(3 * r + col, p) = dH(r, col);
    G.template block<3, 1>(9, p) = db;
  }
  const Eigen::Matrix<double, 12, 12> cov =
      G * track.P.template block<kParams, kParams>(3, 3) * G.transpose();
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col)
      c.matrix_sigma(r, col) = std::sqrt(std::max(cov(3 * r + col, 3 * r + col), 0.0));
  bool converged = true;
  bool any_observable = false;
  for (int i = 0; i < 3; ++i) {
    c.scale_sigma[i] = c.matrix_sigma(i, i);
    c.bias_sigma_radps[i] = Model::kHasBias ? std::sqrt(std::max(cov(9 + i, 9 + i), 0.0)) : 0.0;
    c.observable[i] = c.scale_sigma[i] < kObservableFraction * settings_.initial_scale_sigma;
    any_observable = any_observable || c.observable[i];
    if (c.observable[i] && (c.scale_sigma[i] > kConvergedScaleSigma ||
                            (Model::kHasBias && c.bias_sigma_radps[i] > kConvergedBiasSigma_radps)))
      converged = false;
  }
  c.accel_model = options_.accel_model;
  c.mag_model = mag_estimated_ ? options_.mag_model : MagModel::none;
  // σ of r's component `at` (never called without r: its models are none then)
  const auto sigma_of = [&]([[maybe_unused]] int at) {
    if constexpr (kRefParams == 0) return 0.0;
    else return std::sqrt(std::max(track.P(kRefAt + at, kRefAt + at), 0.0));
  };
  // the pose fit's estimate and σ until it hands over (§7)
  const bool from_fit = accel_estimated_ && !accel_handed_over_;
  const RefModel::Params r = from_fit ? correction_ref() : full_ref(track.ref);
  const auto accel_sigma_of = [&](int at) {
    return from_fit ? accel_fit_.sigma(at) : sigma_of(at);
  };
  if (accel_estimated_) {
    c.accel.matrix = RefModel::accel_matrix(r);
    if (accel_misalignment_estimated_) {
      for (int k = 0; k < 3; ++k)
        c.accel.matrix_sigma(RefModel::misalignment_row(k), RefModel::misalignment_col(k)) =
            accel_sigma_of(RefModel::kAccelMisalignmentAt + k);
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (accel_estimated_) {
      c.accel.bias_mps2[i] = RefModel::accel_bias_mps2(r)[i];
      c.accel.bias_sigma_mps2[i] = accel_sigma_of(RefModel::kAccelBiasAt + i);
      c.accel.scale_sigma[i] = accel_sigma_of(RefModel::kAccelScaleAt + i);
      c.accel.matrix_sigma(i, i) = c.accel.scale_sigma[i];
      bool observable =
          c.accel.bias_sigma_mps2[i] < kObservableFraction * settings_.initial_accel_bias_sigma_mps2;
      if (accel_scale_estimated_)
        observable = observable &&
                     c.accel.scale_sigma[i] < kObservableFraction * settings_.initial_accel_scale_sigma;
      c.accel.observable[i] = observable;
    }
    if (mag_estimated_ && hard_iron_handed_over_) {
      c.mag.hard_iron_uT[i] = RefModel::hard_iron_uT(r)[i];
      c.mag.hard_iron_sigma_uT[i] = sigma_of(RefModel::kHardIronAt + i);
    } else if (mag_estimated_) {  // the sphere fit's, until the field serves as a reference
      c.mag.hard_iron_uT[i] = sphere_fit_.hard_iron_uT()[i];
      c.mag.hard_iron_sigma_uT[i] =
          std::sqrt(std::max(sphere_fit_.hard_iron_covariance_uT2()(i, i), 0.0));
    }
    c.mag.observable[i] =
        mag_estimated_ &&
        c.mag.hard_iron_sigma_uT[i] < kObservableFraction * settings_.initial_hard_iron_sigma_uT;
  }
  if (mag_estimated_)
    c.mag.field_uT = hard_iron_handed_over_ ? mag_norm_ref_uT() : sphere_fit_.field_uT();
  c.converged = converged && any_observable;
  c.samples = samples_;
  c.updates = updates_;
  c.time_s = samples_ ? now_s_ - first_time_s_ : 0.0;
  return c;
}

template class RobustCalibrator<3, 0>;
template class RobustCalibrator<6, 0>;
template class RobustCalibrator<12, 0>;
template class RobustCalibrator<3, ReferenceErrorModel::kDiagonalParams>;
template class RobustCalibrator<6, ReferenceErrorModel::kDiagonalParams>;
template class RobustCalibrator<12, ReferenceErrorModel::kDiagonalParams>;
template class RobustCalibrator<12, ReferenceErrorModel::kParams>;

}  // namespace imucal::filter
