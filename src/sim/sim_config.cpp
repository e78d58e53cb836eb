#include "sim/sim_config.hpp"

#include <cmath>
#include <sstream>
#include <string>
#include <string_view>

#include "imucal/core/error.hpp"

namespace imucal::sim {

namespace {

constexpr double kMaxRate_hz = 100000.0;
constexpr double kMaxDuration_s = 1e7;
constexpr double kMaxScale = 10.0;
constexpr double kMaxBias_radps = 100.0;
constexpr double kMaxMisalignment_rad = 0.5;
constexpr double kMaxField_uT = 1000.0;
constexpr int kMaxDisturbances = 1000;
constexpr double kMaxLeverArm_m = 10.0;
constexpr double kMaxRotationRate_radps = 50.0;

[[noreturn]] void fail(std::string_view option, std::string_view requirement, double value) {
  std::ostringstream os;
  os.precision(17);
  os << option << ": must be " << requirement << ", got " << value;
  throw ConfigError(os.str());
}

// lo_open / hi_open: whether the bound itself is excluded.
void check_range(std::string_view option, double value, double lo, double hi, bool lo_open,
                 std::string_view requirement) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (!ok) fail(option, requirement, value);
}

}  // namespace

double resolved_duration_s(const SimConfig& config) {
  if (config.duration_s) return *config.duration_s;
  switch (config.scenario) {
    case Scenario::paper:
      return kPaperDuration_s;
    case Scenario::tumble:
      return kTumbleDuration_s;
    case Scenario::stationary:
      return kStaticDuration_s;
  }
  return kPaperDuration_s;
}

Vec3d resolved_lever_arm_m(const SimConfig& config) {
  if (config.lever_arm_m) return *config.lever_arm_m;
  return config.scenario == Scenario::tumble ? kTumbleLeverArm_m : Vec3d{0.0, 0.0, 0.0};
}

double resolved_mag_rate_hz(const SimConfig& config) {
  return config.mag_rate_hz.value_or(config.rate_hz);
}

void validate(const SimConfig& c) {
  check_range("--rate-hz", c.rate_hz, 0.0, kMaxRate_hz, true, "in (0, 100000] Hz");
  const double duration_s = resolved_duration_s(c);
  check_range("--duration-s", duration_s, 0.0, kMaxDuration_s, true, "in (0, 1e7] s");
  if (std::llround(duration_s * c.rate_hz) < 1) {
    fail("--duration-s", "long enough for one sample at --rate-hz", duration_s);
  }
  if (c.scenario == Scenario::paper && duration_s < kPaperRotations * kPaperRotation_s) {
    fail("--duration-s", ">= 180 s for the paper scenario (18 rotations of 10 s)", duration_s);
  }
  for (double s : c.scale) check_range("--scale", s, 0.0, kMaxScale, true, "in (0, 10]");
  for (double b : c.bias_radps) {
    check_range("--bias-radps", b, -kMaxBias_radps, kMaxBias_radps, false,
                "in [-100, 100] rad/s");
  }
  check_range("--misalignment-rad", c.misalignment_rad, 0.0, kMaxMisalignment_rad, false,
              "in [0, 0.5] rad");
  const double kHuge = 1e9;
  check_range("--gyro-noise-radps", c.gyro_noise_radps, 0.0, kHuge, false, "finite and >= 0");
  check_range("--accel-noise-mps2", c.accel_noise_mps2, 0.0, kHuge, false, "finite and >= 0");
  check_range("--mag-noise-uT", c.mag_noise_uT, 0.0, kHuge, false, "finite and >= 0");
  check_range("--bias-rw-radps-per-sqrt-s", c.bias_rw_radps_per_sqrt_s, 0.0, kHuge, false,
              "finite and >= 0");
  check_range("--field-uT", c.field_uT, 0.0, kMaxField_uT, false, "in [0, 1000] uT");
  check_range("--dip-deg", c.dip_deg, -90.0, 90.0, false, "in [-90, 90] deg");
  check_range("--mag-rate-hz", resolved_mag_rate_hz(c), 0.0, c.rate_hz, true,
              "in (0, --rate-hz] Hz");
  check_range("--jitter-s", c.jitter_s, 0.0, 1.0 / c.rate_hz, false, "in [0, 1/--rate-hz] s");
  if (c.disturbances < 0 || c.disturbances > kMaxDisturbances) {
    fail("--disturbances", "in [0, 1000]", c.disturbances);
  }
  for (double r : resolved_lever_arm_m(c)) {
    check_range("--lever-arm-m", r, -kMaxLeverArm_m, kMaxLeverArm_m, false, "in [-10, 10] m");
  }
  if (c.random_attitude && c.scenario != Scenario::stationary) {
    throw ConfigError("--random-attitude: only for the static scenario");
  }
  const std::array<bool, 3> all_axes{true, true, true};
  if (c.paper_axes != all_axes && c.scenario != Scenario::paper)
    throw ConfigError("--paper-axes: only for the paper scenario");
  if (!c.paper_axes[0] && !c.paper_axes[1] && !c.paper_axes[2])
    throw ConfigError("--paper-axes: name at least one of x, y and z");
  check_range("--rotation-rate-radps", c.rotation_rate_radps, 0.0, kMaxRotationRate_radps, true,
              "in (0, 50] rad/s");
  for (double b : c.accel_bias_mps2)
    check_range("--accel-bias-mps2", b, -50.0, 50.0, false, "in [-50, 50] m/s^2");
  for (double s : c.accel_scale) check_range("--accel-scale", s, 0.0, kMaxScale, true, "in (0, 10]");
  for (double h : c.hard_iron_uT)
    check_range("--hard-iron-uT", h, -kMaxField_uT, kMaxField_uT, false, "in [-1000, 1000] uT");
  check_range("--soft-iron", c.soft_iron, 0.0, 0.3, false, "in [0, 0.3]");
  if (c.temperature_degC)
    check_range("--temperature-degC", *c.temperature_degC, -60.0, 150.0, false, "in [-60, 150] degC");
  check_range("--temperature-rise-degC", c.temperature_rise_degC, -100.0, 100.0, false,
              "in [-100, 100] degC");
  check_range("--temperature-time-constant-s", c.temperature_time_constant_s, 0.0, kMaxDuration_s,
              true, "in (0, 1e7] s");
  for (double k : c.bias_per_degC_radps)
    check_range("--bias-per-degC-radps", k, -0.1, 0.1, false, "in [-0.1, 0.1] rad/s/degC");
  const bool thermal = c.temperature_rise_degC != 0.0 || c.bias_per_degC_radps != Vec3d{0.0, 0.0, 0.0};
  if (thermal && !c.temperature_degC)
    throw ConfigError("--temperature-rise-degC, --bias-per-degC-radps: only with --temperature-degC");
}

}  // namespace imucal::sim
