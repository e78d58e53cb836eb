// The offset's random walk, learnt from how the rests disagree (docs/robust_filter.md §6.2).
// At rest the gyro reads its offset; between two rests k−1 and k, Δt apart, a random walk of
// intensity q moves it by d with E[d_i²] = q²·Δt + v_i, v_i the noise of the two rest means
// (and of the Earth's rate, which a change of pose moves in the body). Where the offset also
// follows the temperature, d is the raw means' difference less k̂·ΔT, with the thermal slope
// k̂ known when asked (eq. 6.4): the sums Σd², Σd·ΔT and ΣΔT² per axis keep every pair.
// Matching the observed d² to that over every pair of rests, with the configured q₀ standing
// for kOffsetWalkPriorSpan_s of data, gives (eq. 6.10)
//     q̂² = (3·T₀·q₀² + Σ_k Σ_i (d_i² − v_i)) / (3·T₀ + 3·Σ_k Δt_k),   q = max(q₀, q̂).
// The configured value is a floor: a data set that agrees with it keeps it. Fixed storage.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "filter/robust_constants.hpp"

namespace imucal::filter {

class OffsetWalkEstimator {
 public:
  // One rest: its mean raw gyro, the variance of that mean per axis, its mean temperature
  // (0 where none is reported), its mid time, and the angle the body turned since the
  // previous rest (for the Earth's rate).
  struct Rest {
    Eigen::Vector3d mean_radps = Eigen::Vector3d::Zero();
    Eigen::Vector3d mean_var_radps2 = Eigen::Vector3d::Zero();
    double temperature_degC = 0.0;
    double time_s = 0.0;
    double turned_since_previous_rad = 0.0;
  };

  explicit OffsetWalkEstimator(double prior_walk_radps_per_sqrt_s = 0.0) { reset(prior_walk_radps_per_sqrt_s); }

  void reset(double prior_walk_radps_per_sqrt_s) {
    prior_ = prior_walk_radps_per_sqrt_s;
    noise_radps2_ = 0.0;
    sum_d2_.setZero();
    sum_d_dt_.setZero();
    sum_dt2_degC2_ = 0.0;
    span_s_ = 0.0;
    pairs_ = 0;
    has_previous_ = false;
  }

  void add_rest(const Rest& rest) {
    if (has_previous_ && rest.time_s > previous_.time_s) {
      // the Earth's rate seen in the body moves by at most Ω·2·sin(θ/2) when the body turns by
      // θ; spread over three axes, an expected (2/9)·(that)² per axis for a random axis
      const double earth_move = robust::kEarthRate_radps * 2.0 * std::sin(0.5 * std::min(rest.turned_since_previous_rad, 3.14159));
      const double earth_var = (2.0 / 9.0) * earth_move * earth_move;
      const Eigen::Vector3d d = rest.mean_radps - previous_.mean_radps;
      const double warmed_degC = rest.temperature_degC - previous_.temperature_degC;
      sum_d2_ += d.cwiseProduct(d);
      sum_d_dt_ += d * warmed_degC;
      sum_dt2_degC2_ += warmed_degC * warmed_degC;
      for (int i = 0; i < 3; ++i)
        noise_radps2_ += rest.mean_var_radps2[i] + previous_.mean_var_radps2[i] + earth_var;
      span_s_ += rest.time_s - previous_.time_s;
      ++pairs_;
    }
    previous_ = rest;
    has_previous_ = true;
  }

  // q in rad/s/√s (eq. 6.10), the offset's thermal slope k̂ taken out of the differences
  double walk_radps_per_sqrt_s(const Eigen::Vector3d& slope_radps_per_degC = Eigen::Vector3d::Zero()) const {
    // Σ (d − k̂·ΔT)² per axis, from the sums
    const Eigen::Vector3d residual2 = sum_d2_ - 2.0 * slope_radps_per_degC.cwiseProduct(sum_d_dt_) +
                                      slope_radps_per_degC.cwiseAbs2() * sum_dt2_degC2_;
    const double excess_radps2 = residual2.sum() - noise_radps2_;
    const double prior_weight = 3.0 * robust::kOffsetWalkPriorSpan_s;
    const double estimate2 = (prior_weight * prior_ * prior_ + excess_radps2) / (prior_weight + 3.0 * span_s_);
    return std::max(prior_, std::sqrt(std::max(estimate2, 0.0)));
  }
  long pairs() const { return pairs_; }

 private:
  double prior_ = 0.0;
  double noise_radps2_ = 0.0;           // Σ of the means' and the Earth's rate's variances
  Eigen::Vector3d sum_d2_ = Eigen::Vector3d::Zero();    // Σ d² per axis
  Eigen::Vector3d sum_d_dt_ = Eigen::Vector3d::Zero();  // Σ d·ΔT per axis
  double sum_dt2_degC2_ = 0.0;                           // Σ ΔT²
  double span_s_ = 0.0;
  long pairs_ = 0;
  bool has_previous_ = false;
  Rest previous_;
};

}  // namespace imucal::filter
