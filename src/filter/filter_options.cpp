#include "imucal/filter/filter_options.hpp"

namespace imucal::filter {

std::string_view to_string(Method method) {
  return method == Method::paper ? "paper" : "robust";
}

std::string_view to_string(GyroModel model) {
  switch (model) {
    case GyroModel::scale: return "scale";
    case GyroModel::scale_bias: return "scale_bias";
    case GyroModel::full: return "full";
  }
  return "scale_bias";
}

std::string_view to_string(Reference reference) {
  return reference == Reference::accel ? "accel" : "attitude";
}

std::string_view to_string(AccelModel model) {
  switch (model) {
    case AccelModel::none: return "none";
    case AccelModel::bias: return "bias";
    case AccelModel::scale_bias: return "scale_bias";
    case AccelModel::full: return "full";
  }
  return "none";
}

std::string_view to_string(MagModel model) {
  switch (model) {
    case MagModel::none: return "none";
    case MagModel::hard_iron: return "hard_iron";
    case MagModel::soft_iron: return "soft_iron";
  }
  return "none";
}

std::optional<Method> parse_method(std::string_view text) {
  if (text == "paper") return Method::paper;
  if (text == "robust") return Method::robust;
  return std::nullopt;
}

std::optional<GyroModel> parse_model(std::string_view text) {
  if (text == "scale") return GyroModel::scale;
  if (text == "scale_bias") return GyroModel::scale_bias;
  if (text == "full") return GyroModel::full;
  return std::nullopt;
}

std::optional<Reference> parse_reference(std::string_view text) {
  if (text == "attitude") return Reference::attitude;
  if (text == "accel") return Reference::accel;
  return std::nullopt;
}

std::optional<AccelModel> parse_accel_model(std::string_view text) {
  if (text == "none") return AccelModel::none;
  if (text == "bias") return AccelModel::bias;
  if (text == "scale_bias") return AccelModel::scale_bias;
  if (text == "full") return AccelModel::full;
  return std::nullopt;
}

std::optional<MagModel> parse_mag_model(std::string_view text) {
  if (text == "none") return MagModel::none;
  if (text == "hard_iron") return MagModel::hard_iron;
  if (text == "soft_iron") return MagModel::soft_iron;
  return std::nullopt;
}

std::optional<ModelConflict> find_model_conflict(const FilterOptions& options) {
  if (options.method == Method::paper && options.reference == Reference::accel)
    return ModelConflict{"reference", "the paper method needs the magnetometer (\"attitude\")"};
  if (options.method == Method::paper && options.model == GyroModel::full)
    return ModelConflict{"model", "the paper method estimates \"scale\" or \"scale_bias\" only"};
  if (options.method == Method::paper && options.accel_model != AccelModel::none)
    return ModelConflict{"accel_model", "the paper method estimates the gyro only (\"none\")"};
  if (options.method == Method::paper && options.mag_model != MagModel::none)
    return ModelConflict{"mag_model", "the paper method estimates the gyro only (\"none\")"};
  // The full Sa is upper triangular: the body frame is the accelerometer's, and only a full H
  // can then hold the gyro's misalignment against it.
  if (options.accel_model == AccelModel::full && options.model != GyroModel::full)
    return ModelConflict{"accel_model", "\"full\" needs filter.model \"full\""};
  if (options.reference == Reference::accel && options.mag_model != MagModel::none)
    return ModelConflict{"mag_model", "needs filter.reference \"attitude\""};
  return std::nullopt;
}

}  // namespace imucal::filter
