// The robust filter's fixed constants, in one place. Everything a user may want to tune is a
// RobustSettings key instead (filter_options.hpp); these are the choices of the method itself,
// each with the reason for its value. Sections refer to docs/robust_filter.md.
#pragma once

#include <cstddef>

namespace imucal::filter::robust {

// --- blocks and static intervals (§6) -------------------------------------------------------
inline constexpr double kBlockDuration_s = 0.05;  // a block: the unit the detector classifies
inline constexpr int kMaxBlockTicks = 64;         // a block closes early at this many ticks
// ... and not before it holds this many, so that a slow gyro (25 Hz: 160 ms blocks) still gives
// the detector the samples its spread test needs (QuasiStaticDetector: at least 3).
inline constexpr int kMinBlockTicks = 4;
// zero-rate updates are made over this much rest at once: the same information as one per
// block, a tenth of the updates
inline constexpr double kZeroRateSpan_s = 0.5;
inline constexpr double kZeroRateFloor_radps = 2e-5;  // residual motion of a resting device
// --- the offset and temperature (§6.1) ---------------------------------------------------------
// The Earth's rate: a resting gyro reads it too, in a projection that changes with the pose.
inline constexpr double kEarthRate_radps = 7.292e-5;
// The offset's random walk is learnt from pairs of rests at least this long (eq. 6.10): their
// means are then known to the gyro's noise over a second, far below the drift they compare.
inline constexpr double kOffsetWalkMinRest_s = 1.0;
// ... and the configured walk stands for this much time between rests, so that a trial's
// first pair does not decide it alone.
inline constexpr double kOffsetWalkPriorSpan_s = 60.0;
// A rest longer than this feeds the thermal fit in parts, so that a device left to warm up on
// the bench teaches the slope while it lies there.
inline constexpr double kThermalRestSpan_s = 10.0;

// --- the stretch and the iterated update (§3) -------------------------------------------------
inline constexpr std::size_t kMaxPendingTicks = 1u << 15;  // 164 s at 200 Hz; longer: first order
inline constexpr int kMaxIterations = 8;
// Converged once an iterate moves every component by less than this share of its prior σ:
// Gauss–Newton converges quadratically here, so the next step would be smaller still, far
// below anything the covariance can resolve. (Components with no prior variance never move.)
inline constexpr double kConvergedStep_sigma = 1e-4;
// The stretch at an iterate is integrated afresh only when the first-order form
// ΔR(θ_i) ≈ ΔR(θ_ref)·Exp(J·(θ_i − θ_ref)) moves it by more than this angle: its error is
// second order in it, a negligible share of any fix's noise.
inline constexpr double kRelinearise_rad = 1e-3;
inline constexpr double kDirectionDof = 2.0;  // a unit-vector observation constrains two angles

// --- the bootstrap track (§6) -----------------------------------------------------------------
// Coarse fixes from short stretches while the worst scale σ is above this; afterwards the
// static-to-static comparison alone keeps the iterate in its basin.
inline constexpr double kBootstrapScaleSigma = 3e-3;
// Magnetic fixes while moving, at most: one a second keeps the iterate in its basin at any
// hand-held rate (3 rad/s with a 10 % scale error leaves 0.3 rad between fixes), at a fifth of
// the cost of five a second.
inline constexpr double kBootstrapFixRate_hz = 1.0;
// A brief stop: gravity at a low rate and |f| ≈ g is gravity up to the hand's linear
// acceleration, a tilt error of a few degrees.
inline constexpr double kBriefStopRate_radps = 0.3;
inline constexpr double kBriefStopGravity_mps2 = 0.3;
inline constexpr double kBriefStopTilt_rad = 0.05;

// --- the reference errors (§4, §5) ------------------------------------------------------------
inline constexpr double kFieldNormFloor = 2e-3;  // noise floor of |m|, relative to the field
inline constexpr double kGateSigmas = 3.0;  // slack of the disturbance gates for r's σ
// The accelerometer's errors go to the tracks once the pose fit knows them so well that a
// gravity direction is off by at most this angle (1σ, worst axis; eq. 4.9).
inline constexpr double kAccelHandover_rad = 2e-3;
// ... and only while the poses fit the model: their χ² per pose at most this (eq. 4.10). An
// accelerometer with scale errors of 1–2 % fitted by its offsets alone stays far above it.
inline constexpr double kPoseMisfitHandover = 3.0;
// poses (30° apart) the pose fit needs before it may hand over: bias, scale and bias, full
inline constexpr int kPosesForAccelBias = 4;
// Four poses determine the offsets and may show their misfit (eq. 4.10), but leave it a single
// degree of freedom: on the tumble, one seed's offsets alone fitted four poses of an
// accelerometer 3 % off in scale, and were handed over 0.23 m/s² off at 520σ. The offsets are
// handed over from six poses on, which leave it three.
inline constexpr int kPosesForAccelBiasHandover = 6;
inline constexpr int kPosesForAccelScale = 6;
inline constexpr int kPosesForAccelFull = 9;
// The field becomes a reference once the sphere fit knows the hard iron to this share of the
// field (1σ, worst axis), from at least kHardIronHandoverSamples readings (eq. 5.3).
inline constexpr double kHardIronHandover = 0.01;
inline constexpr long kHardIronHandoverSamples = 50;
// ... and only while the fit's mean NIS says its model holds (eq. 5.4): a sphere fitted to a
// soft-iron ellipsoid, or a field disturbed throughout, stays far above it
inline constexpr double kFieldMisfitHandover = 3.0;
// The soft iron is handed over once every entry of Sm is known to this (1σ): a field direction
// is then off by at most about that angle, which the field fixes' noise then carries.
inline constexpr double kSoftIronHandover = 2e-3;
// The hard-iron model's judge finds soft iron once its roundness χ² (5 degrees of freedom)
// passes this: on a round field a chance of about 1e-7 per test (eq. 5.7) ...
inline constexpr double kSoftIronFoundChi2 = 40.0;
// ... and only once the ellipsoid's shape is known to this (1σ, worst entry of Sm), where its
// linearisation holds: on the paper's experiment with a round field, χ² reached 1,000 while
// the shape's σ was still near its prior of 0.1, and stayed below 12 once σ was below 0.05.
inline constexpr double kSoftIronJudged = 0.02;
// The judge solves its ellipsoid at every this many readings, not at every 16th as the
// soft-iron model's own fit: the hard-iron model's bench step took 218 ns at every 16th and
// 143 ns at every 128th, and soft iron shows at the first test made once the shape is known.
inline constexpr long kSoftIronJudgeEvery = 128;
// The sphere fit takes readings at most at this rate, and only once they have moved on by
// the larger of kSphereSpacing of the field and kSphereSpacingNoises of their noise (eq. 5.1).
inline constexpr double kSphereSampleRate_hz = 20.0;
inline constexpr double kSphereSpacing = 0.05;
inline constexpr double kSphereSpacingNoises = 20.0;

// --- reporting (§7) ---------------------------------------------------------------------------
inline constexpr double kObservableFraction = 0.25;  // σ below this share of the prior

}  // namespace imucal::filter::robust
