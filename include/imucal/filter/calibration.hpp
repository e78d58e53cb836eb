// The calibration object (README, "The calibration methods"): what a calibrator reports.
// measured = H·true + bias, so true = H⁻¹·(measured − bias). Sigmas are 1-σ.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>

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
  bool converged = false;
  std::uint64_t samples = 0;  // gyro ticks processed
  std::uint64_t updates = 0;  // reference updates accepted by the parameter filter
  double time_s = 0.0;        // span of capture time processed
  AccelCalibration accel;
  MagCalibration mag;

  Eigen::Vector3d scale() const { return matrix.diagonal(); }
  // true rate from a measured one, with these parameters
  Eigen::Vector3d correct(const Eigen::Vector3d& measured_radps) const;
};

// The calibration object as JSON (no nulls: non-finite numbers are written as 0 and never expected).
nlohmann::json to_json(const Calibration& calibration);
// The same JSON value as compact text, written without building the tree (the form the socket
// sends). Every double reads back exactly and as a double.
std::string to_json_text(const Calibration& calibration);
// Reads a calibration object; throws InputError naming the missing or malformed key.
Calibration calibration_from_json(const nlohmann::json& object);

}  // namespace imucal::filter
