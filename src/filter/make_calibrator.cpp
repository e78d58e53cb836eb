#include "imucal/error.hpp"
#include "imucal/filter/calibrator.hpp"
#include "imucal/filter/paper_dual_kalman.hpp"
#include "imucal/filter/robust_calibrator.hpp"

namespace imucal::filter {

std::unique_ptr<Calibrator> make_calibrator(const FilterOptions& options) {
  if (options.method == Method::paper && options.reference == Reference::accel)
    throw ConfigError("filter.reference: the paper method needs the magnetometer ('attitude')");
  if (const auto conflict = find_model_conflict(options))
    throw ConfigError("filter." + conflict->key + ": " + conflict->reason);
  if (options.method == Method::paper) {
    switch (options.model) {
      case GyroModel::scale: return std::make_unique<PaperDualKalman<3>>(options);
      case GyroModel::scale_bias: return std::make_unique<PaperDualKalman<6>>(options);
      case GyroModel::full:
        throw ConfigError("filter.model: the paper method estimates 'scale' or 'scale_bias' only");
    }
  }
  switch (options.model) {
    case GyroModel::scale: return std::make_unique<RobustCalibrator<3>>(options);
    case GyroModel::scale_bias: return std::make_unique<RobustCalibrator<6>>(options);
    case GyroModel::full: return std::make_unique<RobustCalibrator<12>>(options);
  }
  return std::make_unique<RobustCalibrator<6>>(options);
}

}  // namespace imucal::filter
