#include "pipeline/resampler.hpp"

#include <cmath>

namespace imucal {

Resampler::Resampler(double rate_hz, double gap_s)
    : rate_hz_(rate_hz),
      period_ns_(static_cast<std::int64_t>(std::llround(1e9 / rate_hz))),
      gap_ns_(static_cast<std::int64_t>(std::llround(gap_s * 1e9))) {}

std::optional<Tick> Resampler::close_tick() {
  std::optional<Tick> out;
  if (gyro_count_ > 0 && gyro_dt_s_ > 0.0) {
    Tick t;
    t.time_s = static_cast<double>(tick_last_gyro_ns_) * 1e-9;
    t.dt_s = gyro_dt_s_;
    t.gyro_radps = gyro_integral_ / gyro_dt_s_;
    t.has_accel = has_accel_;
    t.has_mag = has_mag_;
    t.accel_mps2 = accel_;
    t.mag_uT = mag_;
    t.temperature_degC = temperature_degC_;
    t.has_temperature = has_temperature_;
    t.accel_age_s = static_cast<double>(tick_last_gyro_ns_ - accel_ns_) * 1e-9;
    t.mag_age_s = static_cast<double>(tick_last_gyro_ns_ - mag_ns_) * 1e-9;
    t.accel_fresh = accel_fresh_;
    t.mag_fresh = mag_fresh_;
    t.gap_before = gap_pending_;
    gap_pending_ = false;
    ++counters_.ticks;
    out = t;
  }
  gyro_integral_.setZero();
  gyro_dt_s_ = 0.0;
  gyro_count_ = 0;
  accel_fresh_ = false;
  mag_fresh_ = false;
  return out;
}

std::optional<Tick> Resampler::push(const ImuSample& s) {
  // Each sensor's own times must not go backwards. Sensors sampled at their own instants may
  // interleave (a log writes a magnetometer sample taken 5 ms before the gyro sample beside
  // it): such a sample is still the latest of its sensor, and does not move the grid back.
  const bool backwards = (s.has_gyro() && have_gyro_time_ && s.time_ns < last_gyro_ns_) ||
                         (s.has_accel() && has_accel_ && s.time_ns < accel_ns_) ||
                         (s.has_mag() && has_mag_ && s.time_ns < mag_ns_);
  // A sample without gyro far ahead of the gyro is out of order too (one corrupt time would
  // otherwise move the grid and hold back every sample of its sensor after it).
  std::int64_t lead = 0;
  const bool ahead = !s.has_gyro() && have_gyro_time_ &&
                     (__builtin_sub_overflow(s.time_ns, last_gyro_ns_, &lead) || lead > gap_ns_);
  if (backwards || ahead) {
    ++counters_.non_monotonic;
    return std::nullopt;
  }
  ++counters_.samples;
  std::optional<Tick> out;
  std::int64_t behind = 0;
  if (!started_) {
    started_ = true;
    start_grid(s.time_ns);
  } else if (s.time_ns > tick_end_ns_) {
    out = close_tick();
    // a jump beyond a gap (or beyond what int64 can subtract) starts the grid again there
    if (__builtin_sub_overflow(s.time_ns, tick_end_ns_, &behind) || behind > gap_ns_) {
      start_grid(s.time_ns);
    } else {
      tick_end_ns_ += ((behind + period_ns_ - 1) / period_ns_) * period_ns_;
    }
  }

  if (s.has_gyro()) {
    // A gyro sample covers (previous sample, this one]. The first sample, and the first after a
    // gap, have no known interval: they only start the clock again.
    std::int64_t dt_ns = 0;
    if (have_gyro_time_) {
      if (__builtin_sub_overflow(s.time_ns, last_gyro_ns_, &dt_ns) || dt_ns > gap_ns_) {
        ++counters_.gaps;
        gap_pending_ = true;
        dt_ns = 0;
      }
    }
    have_gyro_time_ = true;
    if (dt_ns > 0) {
      const double dt_s = static_cast<double>(dt_ns) * 1e-9;
      gyro_integral_ += Eigen::Vector3d(s.gyro_radps[0], s.gyro_radps[1], s.gyro_radps[2]) * dt_s;
      gyro_dt_s_ += dt_s;
      ++gyro_count_;
      tick_last_gyro_ns_ = s.time_ns;
    }
    last_gyro_ns_ = s.time_ns;
  }
  if (s.has_accel()) {
    accel_ = Eigen::Vector3d(s.accel_mps2[0], s.accel_mps2[1], s.accel_mps2[2]);
    accel_ns_ = s.time_ns;
    has_accel_ = true;
    accel_fresh_ = true;
  }
  if (s.has_mag()) {
    mag_ = Eigen::Vector3d(s.mag_uT[0], s.mag_uT[1], s.mag_uT[2]);
    mag_ns_ = s.time_ns;
    has_mag_ = true;
    mag_fresh_ = true;
  }
  if (s.has_temperature()) {
    temperature_degC_ = s.temperature_degC;
    has_temperature_ = true;
  }
  return out;
}

std::optional<Tick> Resampler::flush() { return close_tick(); }

void Resampler::start_grid(std::int64_t time_ns) {
  // the sample sits in the middle of its tick, so that regular samples never straddle
  if (__builtin_add_overflow(time_ns, period_ns_ / 2, &tick_end_ns_)) tick_end_ns_ = INT64_MAX;
}

}  // namespace imucal
