// Ground-truth IMU simulator: the reference every accuracy test of the calibration filter runs
// against. Produces samples one at a time (constant memory, any run length).
//
// Frames: see sensor_model.hpp (nav = NWU: x magnetic north, y west, z up; body = nav at the
// identity attitude; gravity (0, 0, -9.80665) m/s^2 in nav).
//
// Time: samples k = 1 .. N, N = round(duration_s * rate_hz). The nominal instant is
// t_k = k / rate_hz; with jitter_s > 0 the true instant is t_k = k / rate_hz + e_k,
// e_k ~ N(0, jitter_s) clipped to +-0.4 / rate_hz (so instants stay strictly increasing), and
// time_ns is the true instant. t_0 = 0 is the start of the motion; the device is at rest
// before it and after the scenario ends.
//
// Truth attitude: R_nav_from_body(0) is level facing +x (identity), or a random fixed attitude
// for the static scenario with random_attitude. Each sample interval is integrated exactly for
// piecewise-constant rates (paper, static) and with 4th-order Magnus sub-steps of at most 1 ms
// for smooth rate profiles (tumble); the mean rate of the interval is then defined as
// w_k = Log(R_{k-1}^T R_k) / (t_k - t_{k-1}), and R_k = R_{k-1} Exp(w_k (t_k - t_{k-1})), so that
// integrating the error-free gyro reproduces the truth attitude exactly.
//
// Sensors, every sample:
//   gyro   (mean over (t_{k-1}, t_k]): H w_k + b(t_k) + n,  H = diag(scale)(I + M),
//          M off-diagonal ~ N(0, misalignment_rad), b(t_k) = b(t_{k-1}) + sigma_rw sqrt(dt) n.
//   accel  (instantaneous at t_k): specific_force_body_mps2(R_k, omega(t_k), alpha(t_k), r) + n.
//   mag    (instantaneous at t_k, only on the samples nearest the magnetometer's own nominal
//          instants j / mag_rate_hz, j = 1, 2, ...): R_k^T (m_nav + disturbance_nav(t_k)) + n.
// Rates are left-continuous: at a switching instant the rate of the ending piece applies.
// Accelerometer and magnetometer carry white noise only (they are treated as calibrated).
//
// Randomness: std::mt19937_64 streams, each seeded from (seed, purpose) through std::seed_seq,
// one per purpose (misalignment, motion, disturbances, jitter, gyro noise, bias walk, accel
// noise, mag noise), each drawn in a fixed order; the same config and seed give bit-identical
// output, and changing one noise level does not change the realisation of the others.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>

#include "core/imu_sample.hpp"
#include "sim/sim_config.hpp"
#include "sim/sim_state.hpp"
#include "sim/sim_truth.hpp"

namespace imucal::sim {

class ImuSimulator {
 public:
  // Throws imucal::ConfigError naming the option of an invalid setting (see validate()).
  explicit ImuSimulator(const SimConfig& config);
  ~ImuSimulator();
  ImuSimulator(ImuSimulator&&) noexcept;
  ImuSimulator& operator=(ImuSimulator&&) noexcept;
  ImuSimulator(const ImuSimulator&) = delete;
  ImuSimulator& operator=(const ImuSimulator&) = delete;

  // Produces the next sample (gyro and accel always, mag on its own rate) and returns true, or
  // returns false and leaves `out` untouched once all samples() have been produced.
  // Never throws, never allocates.
  bool next(ImuSample& out);

  // Truth state at the latest sample instant (index 0 and the initial attitude before next()).
  const SimState& state() const;
  // Shorthand for state().R_nav_from_body.
  const Eigen::Matrix3d& attitude() const;

  // The run's truth; bias_radps is the bias at the latest sample, i.e. the end-of-run bias once
  // next() has returned false.
  SimTruth truth() const;

  // Total number of samples of the run.
  std::int64_t samples() const;

  const SimConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imucal::sim
