// The robust dual filter, the default method; its mathematics is docs/robust_filter.md, and its
// pieces each have a file and a unit test (docs/robust_filter.md §8):
//   - MotionSegmenter: ticks into 50 ms blocks, static between two static candidates (§6);
//   - two AttitudeTracks, each owning its stretch of gyro ticks since its last attitude update
//     (§2, §3.1). The published static track is updated only at quasi-static intervals, so each
//     update compares the rotation between two of them with the gyro in between (on hand-held
//     motion, references taken while moving are biased by ~1 %). While its scales are still
//     uncertain, a bootstrap track also takes coarse fixes from short stretches (magnetic fixes
//     while moving; gravity at brief stops when there is no magnetometer); the static track's
//     iterated update starts from the bootstrap's parameters, so that a long stretch with
//     large initial errors does not wrap past π. Nothing of the bootstrap's own information
//     reaches the published estimate;
//   - iterated_stretch_update (stretch_update.hpp): direction and norm fixes against the
//     stretch integrated at every Gauss–Newton iterate, with Schmidt's consider update (§3, §4.1);
//   - zero_rate_update: the offset at rest (eq. 6.1); ThermalOffsetFit: its dependence on the
//     sensor's temperature, from the rests, when the device reports one (§6.1);
//   - ReferenceErrorFits: the accelerometer's pose fit and the hard-iron sphere fit, until they
//     hand over to the tracks (§4.3, §5); DisturbanceGates: field strength and dip (§4.2);
//   - report_gyro and SettleRule: the published values, σ and observable (§7); CoverageTracker
//     and assess (guidance.hpp): coverage, progress, converged and needs (docs/guidance.md).
// This class decides which fixes each track takes and when, and keeps the adaptive noise
// scales, the prior and the counters. Filter 1 smooths the calibrated body rate ω = W·(m − b)
// for streaming (a random walk on the calibrated rate).
// Numerical failure (non-finite covariance) resets the filter to its prior with a logged
// reason; it never emits NaN. Not thread-safe; step() does not allocate.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>

#include "filter/attitude_track.hpp"
#include "filter/calibrator.hpp"
#include "imucal/filter/coverage.hpp"
#include "filter/disturbance_gates.hpp"
#include "filter/guidance.hpp"
#include "filter/gyro_error_model.hpp"
#include "filter/kalman.hpp"
#include "filter/motion_segmenter.hpp"
#include "filter/offset_walk_estimator.hpp"
#include "filter/reference_error_fits.hpp"
#include "filter/reference_error_model.hpp"
#include "filter/reference_fix.hpp"
#include "filter/thermal_offset_fit.hpp"
#include "reference/quasi_static_detector.hpp"

namespace imucal::filter {

// kRefParams: the leading components of ReferenceErrorModel's r the tracks carry: 0 when
// neither the accelerometer's nor the magnetometer's errors are estimated (a gyro-only filter
// pays nothing), kAccelParams when only the accelerometer's offset and scale are,
// kDiagonalParams with the hard iron, or all kParams with the accelerometer's misalignment
// (make_calibrator chooses).
template <int kParams, int kRefParams>
class RobustCalibrator final : public Calibrator {
 public:
  static_assert(kRefParams == 0 || kRefParams == ReferenceErrorModel::kAccelParams ||
                kRefParams == ReferenceErrorModel::kDiagonalParams ||
                kRefParams == ReferenceErrorModel::kParams);
  using Track = AttitudeTrack<kParams, kRefParams>;
  static constexpr int kState = Track::kState;
  static constexpr int kRefAt = Track::kRefAt;
  using Model = GyroErrorModel<kParams>;

  explicit RobustCalibrator(const FilterOptions& options);

  void step(const Tick& tick) override;
  Calibration calibration() const override;
  Eigen::Vector3d rate_estimate_radps() const override { return rate_; }
  void reset(const Calibration& prior) override;
  FilterCounters counters() const override;

 private:
  using RefModel = ReferenceErrorModel;
  using RefParams = typename Track::RefParams;
  // the tracks carry the accelerometer's errors / the hard iron too
  static constexpr bool kCarriesAccel = kRefParams >= RefModel::kAccelParams;
  static constexpr bool kCarriesHardIron = kRefParams >= RefModel::kDiagonalParams;
  // the track's r as the full vector of ReferenceErrorModel (zero when none is estimated)
  static RefModel::Params full_ref(const RefParams& r) {
    RefModel::Params full = RefModel::Params::Zero();
    if constexpr (kRefParams > 0) full.template head<kRefParams>() = r;
    return full;
  }
  struct StaticFix {  // sums over the static span not yet turned into fixes
    reference::SensorBlockStats accel;
    reference::SensorBlockStats mag;
    double span_s = 0.0;      // averaged so far
    double interval_s = 0.0;  // length of the open static interval
  };
  struct ThermalRest {  // the open rest's raw gyro, for the thermal fit (§6.1)
    Eigen::Vector3d raw_sum_radps = Eigen::Vector3d::Zero();
    double count = 0.0;
    double temperature_sum_degC = 0.0;  // per gyro tick
    double duration_s = 0.0;
  };
  struct WalkRest {  // the open rest's raw gyro, for the offset's random walk (eq. 6.10)
    Eigen::Vector3d raw_sum_radps = Eigen::Vector3d::Zero();
    double temperature_sum_degC = 0.0;  // per gyro tick
    double count = 0.0;
    double duration_s = 0.0;
    double end_time_s = 0.0;
  };
  struct StaticDirections {  // one static fix, as both tracks use it
    Eigen::Vector3d accel_reading;  // mean, raw
    double gravity_var;
    double gravity_norm_var;        // of |f|, m²/s⁴ (accelerometer errors estimated)
    bool mag_ok;
    Eigen::Vector3d mag_reading;    // mean, raw
    double mag_var;
    double mag_norm_var;            // of |m| − |m at the anchor|, µT² (hard iron estimated)
  };

  const Track& published() const;  // the static track once it has compared two intervals
  // the block pipeline: classify, then the static and moving blocks' uses (§6)
  void close_block();
  void commit(MotionBlock& block, bool is_static);
  void bootstrap_motion_fixes(MotionBlock& block);
  bool bootstrap_brief_stop_fix(const MotionBlock& block);  // false: not a brief stop
  void emit_static_fixes();
  StaticDirections static_directions();  // of the static span gathered so far
  void static_update(Track& track, const StaticDirections& d, const Track& start);
  void sync_bootstrap();
  bool bootstrap_wanted() const;
  // the tracks' updates, with the process noise, the counters and the numerical guard
  void append_pending(Track& track, const GyroTick* ticks, int count, bool defer = false) const;
  void propagate_pending(Track& track) const;
  // Iterated update of the track's attitude at the end of its pending stretch with kFixes
  // direction fixes, the Gauss–Newton iterate starting at start's θ; returns false when the
  // innovation gate refused it (the track is then propagated).
  template <int kFixes, int kNorms = 0>
  bool segment_update(Track& track, const std::array<DirectionFix, kFixes>& fixes,
                      const Track& start, const std::array<NormFix, kNorms>& norms = {});
  void zero_rate_update(Track& track, const reference::BlockStatistics& block);
  void flush_zero_rate();  // the zero-rate update of the static blocks gathered so far
  void add_walk_rest(const MotionBlock& block);  // a static block of the open rest (eq. 6.10)
  void close_walk_rest();  // the rest just ended, for the offset's random walk (eq. 6.10)
  double offset_walk() const;  // q of eq. 6.10, in rad/s/√s
  void guard_numerics(const Track& updated);  // after an update of that track
  TrackNoise track_noise() const;
  bool estimates_reference_errors() const { return accel_estimated_ || mag_estimated_; }
  // the field serves as a reference (its hard iron is known enough)
  bool mag_usable() const;
  // a magnetometer reading corrected by the handed-over soft iron (eq. 5.5), else as it is
  Eigen::Vector3d corrected_field_reading(const Eigen::Vector3d& mag_uT) const;
  // r as the accelerometer's corrections see it: the pose fit's accelerometer errors until
  // they are handed over, the published track's after
  RefModel::Params correction_ref() const;
  // both tracks restart from the prior, with the handed-over reference errors (eq. 4.9);
  // keep_start: the iterations start from the current estimate of θ, not the prior's mean
  void restart_tracks_from_prior(bool keep_start);
  // the pose fit found the offsets alone too few (eq. 4.10): the scale is estimated from now on
  void estimate_accel_scale_too();
  // one reading for the sphere fit; hands its estimate to the tracks once good enough (eq. 5.3)
  void observe_hard_iron(const Eigen::Vector3d& mag_uT, double time_s, double noise_var_uT2);
  double gravity_slack_mps2() const;  // 3 σ of |f| from the accelerometer's errors
  double field_norm_slack_uT() const;
  double dip_slack_rad() const;
  double mag_norm_ref_uT() const;
  void set_prior(const Eigen::Matrix3d& h, const Eigen::Vector3d& bias_radps,
                 const Eigen::Vector3d& scale_sigma, const Eigen::Vector3d& bias_sigma_radps,
                 double misalignment_sigma, const AccelCalibration& accel,
                 const MagCalibration& mag);
  void drop_attitude();   // both tracks' attitudes and stretches are forgotten
  void restart_stream();  // and the block pipeline too (after a gap)
  static void anchor_attitude(Track& track, const StaticDirections& d);
  double offset_sigma_radps() const;
  double worst_scale_sigma(const Track& track) const;
  void report_references(const Track& track, Calibration& c) const;  // accel and mag (§7)
  Calibration estimate() const;  // the values and σ, without the guidance
  SettleInputs settle_inputs(AccelModel reported) const;
  // a block's mean field, from the centre the hard iron is known to, for the coverage
  void observe_field_coverage(const reference::SensorBlockStats& mag);
  // the offset's temperature dependence (§6.1): the tick's gyro without k̂·(T − T_ref), the
  // rests' use, and the report
  bool uses_temperature() const;
  Eigen::Vector3d thermally_corrected_gyro(const Tick& tick);
  void start_thermal(double temperature_degC);
  void add_thermal_rest(const MotionBlock& block);
  void close_thermal_rest();
  void report_thermal(Calibration& c) const;

  FilterOptions options_;
  RobustSettings settings_;
  Track static_;     // static-to-static comparisons only: what is published
  Track bootstrap_;  // also fixes taken while moving: a starting point, never published
  bool bootstrap_active_ = true;
  DisturbanceGates gates_;
  // reference errors
  bool accel_estimated_ = false;
  bool accel_scale_estimated_ = false;
  bool accel_misalignment_estimated_ = false;
  bool mag_estimated_ = false;
  ReferenceErrorFits::Found prior_found_;  // what the last prior's fits had found beyond the models
  ReferenceErrorFits fits_;  // until they hand over, the accelerometer's and hard iron's own fits

  ThermalOffsetFit thermal_;
  bool thermal_active_ = false;       // a temperature has been seen since the last prior
  std::optional<ThermalCalibration> thermal_prior_;
  Eigen::Vector3d thermal_slope_radps_per_degC_ = Eigen::Vector3d::Zero();  // k̂ the ticks lose
  double temperature_degC_ = 0.0;     // the latest reported
  ThermalRest thermal_rest_;

  MotionSegmenter segmenter_;
  StaticFix static_fix_;
  reference::BlockStatistics zero_rate_;  // static blocks not yet used for a zero-rate update
  double last_mag_fix_time_s_ = -1e300;
  Eigen::Vector3d last_mag_uT_ = Eigen::Vector3d::Zero();  // to recognise sample-and-hold
  AdaptiveNoiseScale gravity_scale_;     // static gravity fixes (learnt by the static track)
  AdaptiveNoiseScale mag_scale_;         // static magnetic fixes (learnt by the static track)
  AdaptiveNoiseScale motion_mag_scale_;  // magnetic fixes while moving (bootstrap track)
  AdaptiveNoiseScale brief_stop_scale_;  // gravity fixes at brief stops (bootstrap track)
  reference::QuasiStaticDetector detector_;

  // filter 1
  Eigen::Vector3d rate_ = Eigen::Vector3d::Zero();
  double rate_var_ = 1.0;

  // prior, for numerical resets
  typename Model::Params prior_theta_;
  RefParams prior_ref_;
  Covariance<kState - 3> prior_param_cov_;

  // the offset's random walk the tracks' process carries, learnt from the rests (eq. 6.10)
  OffsetWalkEstimator offset_walk_;
  WalkRest walk_rest_;
  Eigen::Matrix3d walk_rest_attitude_ = Eigen::Matrix3d::Identity();
  bool has_walk_rest_attitude_ = false;

  CoverageTracker coverage_;
  SettleClock settle_clock_;

  FilterCounters counters_;  // numerical_resets, poses and handovers filled in by counters()
  std::uint64_t samples_ = 0;
  std::uint64_t updates_ = 0;
  double first_time_s_ = 0.0;
  double now_s_ = 0.0;
  unsigned numerical_resets_ = 0;
};

}  // namespace imucal::filter
