// What the user chooses about a calibration: the method, the gyro error model and the source
// of the reference rotation. The names are the ones used on the command line, in the
// configuration file and in the calibration object (README).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace imucal::filter {

enum class Method { paper, robust };
// scale: measured = diag(h)·true; scale_bias: measured = diag(h)·true + b;
// full: measured = H·true + b with a full 3×3 H (scale and misalignment).
enum class GyroModel { scale, scale_bias, full };
// attitude: gravity (accelerometer) and Earth field (magnetometer);
// accel: gravity only, for devices without a magnetometer.
enum class Reference { attitude, accel };
// What is estimated of the accelerometer's errors, measured = Sa·f + ba (f: specific force):
// none: taken as perfect; bias: ba; scale_bias: ba and a diagonal Sa; full: ba and a full
// 3×3 Sa (scale and misalignment).
enum class AccelModel { none, bias, scale_bias, full };
// What is estimated of the magnetometer's errors, measured = Sm·m + h: none: taken as perfect;
// hard_iron: h; soft_iron: h and a symmetric Sm.
enum class MagModel { none, hard_iron, soft_iron };

std::string_view to_string(Method method);
std::string_view to_string(GyroModel model);
std::string_view to_string(Reference reference);
std::string_view to_string(AccelModel model);
std::string_view to_string(MagModel model);
std::optional<Method> parse_method(std::string_view text);
std::optional<GyroModel> parse_model(std::string_view text);
std::optional<Reference> parse_reference(std::string_view text);
std::optional<AccelModel> parse_accel_model(std::string_view text);
std::optional<MagModel> parse_mag_model(std::string_view text);

// Settings of the paper's dual filter (eq. 8–11 of docs/paper_method.md). Each noise is a 1-σ
// value in the unit named.
struct PaperSettings {
  double rate_process_radps = 0.001;      // Q^x: random-walk step of the body rate per sample
  double rate_measurement_radps = 0.005;  // R^x: gyro noise per sample
  double param_process = 0.0;             // Q^w: random-walk step of each parameter per filter-2
                                          // update (each fresh accelerometer sample)
  double reference_measurement_radps = 0.3;  // R^w: noise of the eq. 22 reference rate
  double initial_scale_sigma = 0.1;       // prior σ of each h; P^w(0) of 1/h is (σ/h²)²
  double initial_bias_sigma_radps = 0.1;  // P^w(0) for the offsets
};

// Settings of the robust method. Zero means "estimate from the data".
struct RobustSettings {
  double rate_process_radps = 0.05;  // filter 1: random-walk step of the streamed rate per tick
  double gyro_noise_radps = 0.0;     // per-sample gyro noise; 0: measured in static intervals
  double accel_noise_mps2 = 0.0;     // per-sample accelerometer noise; 0: measured
  double mag_noise_uT = 0.0;         // per-sample magnetometer noise; 0: measured
  double tilt_floor_rad = 2e-4;      // irreducible error of a gravity direction fix
  double heading_floor_rad = 2e-3;   // irreducible error of a magnetic direction fix
  double bias_instability_radps_per_sqrt_s = 1e-5;  // random walk of the offsets
  double initial_scale_sigma = 0.1;       // prior 1-σ of each scale factor
  double initial_bias_sigma_radps = 0.1;  // prior 1-σ of each offset
  double initial_misalignment_sigma = 0.02;  // prior 1-σ of each off-diagonal of H (full model)
  // Priors of the reference errors, at the extremes of ordinary MEMS datasheets.
  double initial_accel_bias_sigma_mps2 = 0.5;  // prior 1-σ of each accelerometer offset (~50 mg)
  double initial_accel_scale_sigma = 0.03;     // prior 1-σ of each accelerometer scale factor
  double initial_accel_misalignment_sigma = 0.02;  // prior 1-σ of each off-diagonal of Sa (full)
  double initial_hard_iron_sigma_uT = 60.0;    // prior 1-σ of each hard-iron offset
  double initial_soft_iron_sigma = 0.1;        // prior 1-σ of each entry of Sm − I
  // prior 1-σ of the offset's change per degree (0.06 °/s/°C); 0: a reported temperature is not
  // used
  double initial_offset_thermal_slope_sigma_radps_per_degC = 1e-3;
  double gravity_mps2 = 9.80665;               // |g| at the device: sets the accelerometer's scale
  double gravity_norm_floor_mps2 = 2e-3;       // irreducible error of |f| at rest (vibration,
                                               // the accelerometer's own drift and nonlinearity)
  double static_min_s = 0.3;         // shortest quasi-static interval that gives attitude fixes
  double fix_interval_s = 2.0;       // longest averaging of one static attitude fix
  double mag_fix_rate_hz = 20.0;     // magnetic fixes per second while moving (at most)
  double rate_model_error = 2e-4;    // relative rate error the linear model leaves (e.g. the
                                     // scale's dependence on rate): attitude error per rad turned
  double mag_timing_s = 0.005;       // uncertainty of the magnetometer's timing against the gyro
  double chi2_gate = 25.0;           // innovation gate (normalised innovation squared)
  double field_norm_gate = 0.03;     // relative change of |m| that flags magnetic disturbance
  double dip_gate_rad = 0.035;       // change of the dip angle that flags magnetic disturbance
};

// The σ at or below which each kind of parameter has settled: a calibration is `converged` once
// every parameter its models estimate is observable and has settled (docs/guidance.md §1). One
// set for both methods; the defaults are what a navigation filter downstream can rely on.
struct SettleTargets {
  double gyro_scale = 2e-3;          // of each scale factor: 0.1° in a 50° turn
  double gyro_misalignment = 2e-3;   // of each off-diagonal of H (full model), rad
  double gyro_offset_radps = 2e-4;   // of each offset (0.011 °/s)
  double accel_offset_mps2 = 0.02;   // of each accelerometer offset: 0.12° of tilt
  double accel_scale = 2e-3;         // of each accelerometer scale factor
  double accel_misalignment = 2e-3;  // of each off-diagonal of Sa (full model)
  double hard_iron_uT = 1.0;         // of each hard-iron offset: 1.1° of heading in 50 µT
  double soft_iron = 0.01;           // of each entry of Sm
};

struct FilterOptions;

// A choice of models the robust or paper method cannot honour: the configuration key (below
// `filter`) and why. Checked by the configuration reader and by make_calibrator alike.
struct ModelConflict {
  std::string key;
  std::string reason;
};
std::optional<ModelConflict> find_model_conflict(const FilterOptions& options);

// The accelerometer model a method estimates unless told otherwise. The robust method estimates
// the offsets, which every uncalibrated accelerometer has and which bias the gyro's scale
// factors through the rests' gravity directions; it finds the scale factors too when the
// rests show them. The paper method estimates the gyro only.
constexpr AccelModel default_accel_model(Method method) {
  return method == Method::paper ? AccelModel::none : AccelModel::bias;
}

// The model a calibration reports when the filter grew the configured one itself: the scale
// factors found under the offsets' model, the soft iron found under the hard iron's (eq. 4.10,
// 5.7). A saved state with such a model belongs to that configuration.
constexpr bool grown_from(AccelModel configured, AccelModel reported) {
  return configured == AccelModel::bias && reported == AccelModel::scale_bias;
}
constexpr bool grown_from(MagModel configured, MagModel reported) {
  return configured == MagModel::hard_iron && reported == MagModel::soft_iron;
}

struct FilterOptions {
  Method method = Method::robust;
  GyroModel model = GyroModel::scale_bias;
  Reference reference = Reference::attitude;
  AccelModel accel_model = default_accel_model(Method::robust);
  MagModel mag_model = MagModel::none;
  PaperSettings paper{};
  RobustSettings robust{};
  SettleTargets targets{};
};

}  // namespace imucal::filter
