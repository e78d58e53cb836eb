// The calibration object (README, "The calibration methods"): what a calibrator reports.
// measured = H·true + bias, so true = H⁻¹·(measured − bias). Sigmas are 1-σ.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imucal/filter/coverage.hpp"
#include "imucal/filter/filter_options.hpp"

namespace imucal::filter {

// The accelerometer's errors, measured = matrix·f + bias (f: specific force, m/s²).
struct AccelCalibration {
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();  // Sa (dimensionless)
  Eigen::Vector3d bias_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_sigma_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d scale_sigma = Eigen::Vector3d::Zero();
  // 1-σ of every entry of Sa; reported for the full model only (its diagonal is scale_sigma)
  Eigen::Matrix3d matrix_sigma = Eigen::Matrix3d::Zero();
  std::array<bool, 3> observable{false, false, false};  // per axis: offset and scale
  Eigen::Vector3d scale() const { return matrix.diagonal(); }
  // specific force from a measured one
  Eigen::Vector3d correct(const Eigen::Vector3d& measured_mps2) const;
};

// The magnetometer's errors, measured = soft_iron·m + hard_iron (µT). soft_iron is normalised
// to determinant 1; field_uT is the strength of the field it then measures.
struct MagCalibration {
  Eigen::Vector3d hard_iron_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d hard_iron_sigma_uT = Eigen::Vector3d::Zero();
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d soft_iron_sigma = Eigen::Matrix3d::Zero();  // per entry (soft_iron model)
  double field_uT = 0.0;
  std::array<bool, 3> observable{false, false, false};  // per axis: hard iron
  Eigen::Vector3d correct(const Eigen::Vector3d& measured_uT) const;
};

// The gyro offset's dependence on the sensor's temperature (docs/robust_filter.md §6.1):
// bias(T) = Calibration::bias_radps + offset_slope·(T − temperature_degC).
struct ThermalCalibration {
  double temperature_degC = 0.0;  // the temperature Calibration::bias_radps holds at (the latest)
  Eigen::Vector3d offset_slope_radps_per_degC = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_slope_sigma_radps_per_degC = Eigen::Vector3d::Zero();
  // the lowest and highest temperature of the rests the slope was learnt from
  double rest_min_degC = 0.0;
  double rest_max_degC = 0.0;
  std::array<bool, 3> observable{false, false, false};  // per axis: the slope
};

// The kinds of parameter a calibration settles (docs/guidance.md), each with a target σ in
// SettleTargets. JSON names: to_string.
enum class ParameterKind : std::uint8_t {
  gyro_scale,
  gyro_misalignment,
  gyro_offset,
  accel_offset,
  accel_scale,
  accel_misalignment,
  hard_iron,
  soft_iron,
};
inline constexpr std::size_t kParameterKinds = 8;
std::string_view to_string(ParameterKind kind);

// Per kind and axis, from 0 at the prior σ to 1 at the target σ (docs/guidance.md eq. G.1);
// only the kinds the models estimate are present.
struct Progress {
  std::array<bool, kParameterKinds> estimated{};
  std::array<std::array<double, 3>, kParameterKinds> value{};
};

// The next motion a calibration needs: a stable code for programs, a sentence for people.
struct Need {
  std::string code;
  std::string text;
  bool operator==(const Need&) const = default;
};

struct Calibration {
  std::string device = "imu0";
  Method method = Method::robust;
  GyroModel model = GyroModel::scale_bias;
  Reference reference = Reference::attitude;
  AccelModel accel_model = AccelModel::none;  // accel is reported unless none
  MagModel mag_model = MagModel::none;        // mag is reported unless none
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();  // H (dimensionless)
  Eigen::Vector3d bias_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d scale_sigma = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_sigma_radps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d matrix_sigma = Eigen::Matrix3d::Zero();  // per element (full model)
  std::array<bool, 3> observable{false, false, false};
  // every parameter the models estimate is observable and at or below its target σ
  bool converged = false;
  Progress progress;
  Coverage coverage;
  std::vector<Need> needs;      // empty exactly when converged
  std::optional<double> eta_s;  // until converged, where it can be estimated
  std::uint64_t samples = 0;  // gyro ticks processed
  std::uint64_t updates = 0;  // reference updates accepted by the parameter filter
  double time_s = 0.0;        // span of capture time processed
  AccelCalibration accel;
  MagCalibration mag;
  bool has_thermal = false;  // the device reports its temperature: thermal is estimated
  ThermalCalibration thermal;

  Eigen::Vector3d scale() const { return matrix.diagonal(); }
  // the offset at a temperature (bias_radps without a thermal model)
  Eigen::Vector3d bias_at(double temperature_degC) const;
  // true rate from a measured one, with these parameters
  Eigen::Vector3d correct(const Eigen::Vector3d& measured_radps) const;
  // the same at the sensor's temperature
  Eigen::Vector3d correct(const Eigen::Vector3d& measured_radps, double temperature_degC) const;
};

// The calibration object as JSON (no nulls: non-finite numbers are written as 0 and never expected).
nlohmann::json to_json(const Calibration& calibration);
// The same JSON value as compact text, written without building the tree (the form the socket
// sends). Every double reads back exactly and as a double.
std::string to_json_text(const Calibration& calibration);
// Reads a calibration object; throws InputError naming the missing or malformed key.
Calibration calibration_from_json(const nlohmann::json& object);

}  // namespace imucal::filter
