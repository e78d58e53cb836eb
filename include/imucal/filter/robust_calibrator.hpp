// The robust dual filter, the default method; its mathematics is docs/robust_filter.md.
//
// Filter 1 smooths the calibrated body rate ω = W·(m − b) for streaming (random walk, like
// the paper's eq. 8–9, but on the calibrated rate).
// Filter 2 is an error-state Kalman filter over [attitude error δφ (3), parameters θ]:
//   - the gyro is preintegrated on SO(3) with the current θ and its Jacobian between attitude
//     fixes (GyroPreintegration), so the rotation between fixes is compared with the gyro
//     integrated in between, for arbitrary motion, with the error model of eq. 14 as it is
//     (GyroErrorModel; no eq. 15 approximation). The ticks of the stretch are kept, and each fix
//     is an iterated update that integrates them again whenever the iterate has moved beyond
//     the first-order correction ΔR·Exp(J·δθ): a long motion between two static intervals (tens
//     of rad) converges where a single linearised step would not;
//   - two AttitudeTracks (attitude_track.hpp): the published static track is updated only at
//     quasi-static intervals, so each update compares the rotation between two of them with
//     the gyro in between (docs/robust_filter.md §6; on hand-held motion, references taken while moving are
//     biased by ~1 %). While its scales are still uncertain a bootstrap track also takes coarse
//     fixes from short stretches (magnetic fixes while moving; gravity at brief stops when there
//     is no magnetometer), and the static track's iterated update starts from the bootstrap's
//     parameters, so a long stretch with large initial errors does not wrap past π. Nothing of
//     the bootstrap's own information reaches the published estimate;
//   - attitude fixes are direction observations: gravity and the Earth field, averaged over
//     quasi-static intervals (specific force ≈ gravity there);
//     tilt and heading carry separate noise floors, and each source's noise is scaled by the
//     innovation statistics (measurement noise estimated from the data);
//   - zero-rate updates in static intervals observe the offsets directly; the gyro samples of
//     static blocks are used only there (the attitude is held), so no information counts twice;
//   - magnetic disturbance is gated by field norm and dip angle against their reference values,
//     and every update by a chi-square test on its innovation.
// Numerical failure (non-finite covariance) resets the filter to its prior with a logged
// reason; it never emits NaN. Not thread-safe; step() does not allocate.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <vector>

#include "imucal/filter/accel_pose_fit.hpp"
#include "imucal/filter/attitude_track.hpp"
#include "imucal/filter/calibrator.hpp"
#include "imucal/filter/gyro_error_model.hpp"
#include "imucal/filter/gyro_preintegration.hpp"
#include "imucal/filter/hard_iron_sphere_fit.hpp"
#include "imucal/filter/kalman.hpp"
#include "imucal/filter/reference_error_model.hpp"
#include "imucal/filter/static_pose_set.hpp"
#include "imucal/reference/quasi_static_detector.hpp"

namespace imucal::filter {

// Keeps a measurement source's noise scale λ ≥ 1 matched to its innovations:
// λ follows the mean of NIS/dof (each sample's contribution capped, so outliers pull little).
struct AdaptiveNoiseScale {
  double lambda = 1.0;
  void observe(double nis, double dof, double gate) {
    const double ratio = std::min(nis, gate) / dof;
    lambda = std::clamp(lambda * (1.0 + kRate * (ratio - 1.0)), 1.0, 1e4);
  }
  static constexpr double kRate = 0.05;
};


// kRefParams: the leading components of ReferenceErrorModel's r the tracks carry: 0 when
// neither the accelerometer's nor the magnetometer's errors are estimated (a gyro-only filter
// pays nothing), kDiagonalParams, or all kParams with the accelerometer's misalignment
// (make_calibrator chooses).
template <int kParams, int kRefParams>
class RobustCalibrator final : public Calibrator {
 public:
  static_assert(kRefParams == 0 || kRefParams == ReferenceErrorModel::kDiagonalParams ||
                kRefParams == ReferenceErrorModel::kParams);
  static constexpr int kState = AttitudeTrack<kParams, kRefParams>::kState;
  static constexpr int kRefAt = AttitudeTrack<kParams, kRefParams>::kRefAt;
  static constexpr double kBlockDuration_s = 0.05;
  using Model = GyroErrorModel<kParams>;
  using Preintegration = GyroPreintegration<kParams>;

  explicit RobustCalibrator(const FilterOptions& options);

  void step(const Tick& tick) override;
  Calibration calibration() const override;
  Eigen::Vector3d rate_estimate_radps() const override { return rate_; }
  void reset(const Calibration& prior) override;
  FilterCounters counters() const override;

 private:
  using Track = AttitudeTrack<kParams, kRefParams>;
  using RefModel = ReferenceErrorModel;
  using RefParams = typename Track::RefParams;
  // the track's r as the full vector of ReferenceErrorModel (zero when none is estimated)
  static RefModel::Params full_ref(const RefParams& r) {
    RefModel::Params full = RefModel::Params::Zero();
    if constexpr (kRefParams > 0) full.template head<kRefParams>() = r;
    return full;
  }
  static constexpr int kMaxBlockTicks = 64;
  static constexpr std::size_t kMaxPendingTicks = 1u << 15;  // 164 s at 200 Hz
  static constexpr int kMaxIterations = 8;
  struct Block {
    reference::BlockStatistics stats;
    std::array<GyroTick, kMaxBlockTicks> ticks;
    int tick_count = 0;
    int mag_fix_ticks = 0;  // ticks up to and including the magnetic fix's tick
    // the fix's field as measured, the rate then and the sample's age at the tick's end: the
    // field is rotated to the tick's end only if the fix is used (later ticks may replace it)
    Eigen::Vector3d mag_fix_measured_uT = Eigen::Vector3d::Zero();
    Eigen::Vector3d mag_fix_rate_radps = Eigen::Vector3d::Zero();
    double mag_fix_age_s = 0.0;
    bool has_mag_fix = false;
    bool candidate = false;

    // A copy that leaves out the unused tail of the tick array (blocks are copied at every
    // close, and most hold 10 of the 64 ticks).
    void copy_used(const Block& from) {
      std::copy_n(from.ticks.begin(), from.tick_count, ticks.begin());
      stats = from.stats;
      tick_count = from.tick_count;
      mag_fix_ticks = from.mag_fix_ticks;
      mag_fix_measured_uT = from.mag_fix_measured_uT;
      mag_fix_rate_radps = from.mag_fix_rate_radps;
      mag_fix_age_s = from.mag_fix_age_s;
      has_mag_fix = from.has_mag_fix;
      candidate = from.candidate;
    }
  };
  enum class Sensor { accel, mag };
  // A direction observation (eq. 3.3–3.5): a reading of `sensor` in the body at the stretch's
  // end, turned by `rotation` (the field's age), compared with its navigation-frame reference.
  struct DirectionFix {
    Eigen::Vector3d reading;
    const NavDirection* reference;
    Sensor sensor;
    double variance;
    AdaptiveNoiseScale* scale;
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  };
  // A norm observation (eq. 4.4, 4.5): |corrected reading| − |corrected anchor| (mag) or
  // |specific force| (accel, anchor null) equals `target`.
  struct NormFix {
    Eigen::Vector3d reading;
    const NavDirection* anchor;
    Sensor sensor;
    double target;
    double variance;
  };
  struct StaticFix {  // sums over the static span not yet turned into fixes
    reference::SensorBlockStats accel;
    reference::SensorBlockStats mag;
    double span_s = 0.0;      // averaged so far
    double interval_s = 0.0;  // length of the open static interval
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
  void close_block();
  void commit(Block& block, bool is_static);
  void bootstrap_motion_fixes(Block& block);
  bool bootstrap_brief_stop_fix(const Block& block);  // false: not a brief stop
  void emit_static_fixes();
  void static_update(Track& track, const StaticDirections& d,
                     const Track& start);
  void sync_bootstrap();
  bool bootstrap_wanted() const;
  // defer: leave the stretch's geometry to its first use (a fresh stretch only)
  void append_pending(Track& track, const GyroTick* ticks, int count, bool defer = false) const;
  void ensure_integrated(Track& track) const;  // a deferred stretch integrated at track.theta
  void integrate_pending(const Track& track, const typename Model::Params& theta,
                         Preintegration& out) const;
  void propagate_pending(Track& track);
  double stretch_noise_var_rad2(const Track& track) const;  // attitude noise of the stretch (rad²)
  void add_parameter_process_noise(Track& track) const;
  // Iterated update of the track's attitude at the end of its pending stretch with kFixes
  // direction fixes, the Gauss–Newton iterate starting at start's θ; returns false when the
  // innovation gate refused it (the track is then propagated).
  template <int kFixes, int kNorms = 0>
  bool segment_update(Track& track, const std::array<DirectionFix, kFixes>& fixes,
                      const Track& start, const std::array<NormFix, kNorms>& norms = {});
  // the reading as the body at the fix saw it, corrected by r, and its Jacobian ∂x/∂r
  Eigen::Vector3d corrected(Sensor sensor, const RefModel::Params& r,
                            const Eigen::Vector3d& reading, RefModel::Jacobian* jacobian) const;
  Eigen::Vector3d reference_direction(const NavDirection& reference, Sensor sensor,
                                      const RefModel::Params& r,
                                      RefModel::Jacobian* jacobian) const;
  bool estimates_reference_errors() const { return accel_estimated_ || mag_estimated_; }
  bool mag_usable() const;
  // the field serves as a reference (its hard iron is known enough)
  // r as the accelerometer's corrections see it: the pose fit's accelerometer errors until
  // they are handed over, the published track's after
  RefModel::Params correction_ref() const;
  // one static fix for the pose fit; hands its estimate to the tracks once good enough
  void observe_accel_pose(const Eigen::Vector3d& mean_reading_mps2, double mean_noise_var_mps4);
  // both tracks restart from the prior, with the handed-over reference errors (eq. 4.9);
  // keep_start: the iterations start from the current estimate of θ, not the prior's mean
  void restart_tracks_from_prior(bool keep_start);
  // one reading for the sphere fit, taken if it has moved on from the last one it took
  void observe_hard_iron(const Eigen::Vector3d& mag_uT, double time_s, double noise_var_uT2);
  double gravity_slack_mps2() const;  // 3 σ of |f| from the accelerometer's errors
  double field_norm_slack_uT() const;
  double dip_slack_rad() const;
  void zero_rate_update(Track& track, const reference::BlockStatistics& block);
  void flush_zero_rate();  // the zero-rate update of the static blocks gathered so far
  void guard_numerics();
  void set_prior(const Eigen::Matrix3d& h, const Eigen::Vector3d& bias_radps,
                 const Eigen::Vector3d& scale_sigma, const Eigen::Vector3d& bias_sigma_radps,
                 double misalignment_sigma, const AccelCalibration& accel,
                 const MagCalibration& mag);
  void drop_attitude();   // both tracks' attitudes and stretches are forgotten
  void restart_stream();  // and the block pipeline too (after a gap)
  static void anchor_attitude(Track& track, const StaticDirections& d);
  double offset_sigma_radps() const;
  double worst_scale_sigma(const Track& track) const;

  FilterOptions options_;
  RobustSettings settings_;
  Track static_;     // static-to-static comparisons only: what is published
  Track bootstrap_;  // also fixes taken while moving: a starting point, never published
  bool bootstrap_active_ = true;
  // references of the disturbance gates, kept as raw readings so that they follow r
  Eigen::Vector3d mag_norm_ref_reading_ = Eigen::Vector3d::Zero();
  bool has_mag_norm_ref_ = false;
  Eigen::Vector3d dip_ref_accel_reading_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d dip_ref_mag_reading_ = Eigen::Vector3d::Zero();
  bool has_dip_ref_ = false;
  double mag_norm_ref_uT() const;
  double dip_angle_rad(const Eigen::Vector3d& accel_reading, const Eigen::Vector3d& mag_reading) const;
  // reference errors
  bool accel_estimated_ = false;
  bool accel_scale_estimated_ = false;
  bool accel_misalignment_estimated_ = false;
  AccelPoseFit accel_fit_;
  bool accel_handed_over_ = false;  // the fit's estimate now lives in the tracks
  bool mag_estimated_ = false;
  HardIronSphereFit sphere_fit_;
  StaticPoseSet poses_;  // gravity directions of the static fixes, at least 30° apart
  static constexpr int kPosesForAccelBias = 4;
  static constexpr int kPosesForAccelScale = 6;
  static constexpr int kPosesForAccelFull = 9;
  bool hard_iron_handed_over_ = false;  // the fit's estimate now lives in the tracks
  Eigen::Vector3d handed_hard_iron_uT_ = Eigen::Vector3d::Zero();   // as handed over (eq. 5.3)
  Eigen::Matrix3d handed_hard_iron_cov_uT2_ = Eigen::Matrix3d::Zero();
  double last_sphere_sample_time_s_ = -1e300;
  Eigen::Vector3d last_sphere_sample_uT_ = Eigen::Vector3d::Zero();

  double last_static_fix_time_s_ = -1e300;
  Block current_;
  Block previous_;  // waits for the next block to confirm its class
  bool has_previous_ = false;
  bool before_previous_candidate_ = false;
  StaticFix static_fix_;
  static constexpr double kZeroRateSpan_s = 0.5;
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

  FilterCounters counters_;  // numerical_resets, poses and handovers filled in by counters()
  std::uint64_t samples_ = 0;
  std::uint64_t updates_ = 0;
  double first_time_s_ = 0.0;
  double now_s_ = 0.0;
  unsigned numerical_resets_ = 0;
};

}  // namespace imucal::filter
