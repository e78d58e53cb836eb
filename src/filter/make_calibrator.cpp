#include <stdexcept>

#include "imucal/core/error.hpp"
#include "filter/calibrator.hpp"
#include "filter/paper_dual_kalman.hpp"
#include "filter/robust_calibrator.hpp"

namespace imucal::filter {

namespace {
template <int kRefParams>
std::unique_ptr<Calibrator> make_robust(const FilterOptions& options) {
  switch (options.model) {
    case GyroModel::scale: return std::make_unique<RobustCalibrator<3, kRefParams>>(options);
    case GyroModel::scale_bias: return std::make_unique<RobustCalibrator<6, kRefParams>>(options);
    case GyroModel::full: return std::make_unique<RobustCalibrator<12, kRefParams>>(options);
  }
  return std::make_unique<RobustCalibrator<6, kRefParams>>(options);
}
}  // namespace

std::unique_ptr<Calibrator> make_calibrator(const FilterOptions& options) {
  if (const auto conflict = find_model_conflict(options))
    throw ConfigError("filter." + conflict->key + ": " + conflict->reason);
  if (options.method == Method::paper) {
    switch (options.model) {
      case GyroModel::scale: return std::make_unique<PaperDualKalman<3>>(options);
      case GyroModel::scale_bias: return std::make_unique<PaperDualKalman<6>>(options);
      case GyroModel::full:  // find_model_conflict refused it above
        throw std::logic_error("make_calibrator: the paper method with the full gyro model");
    }
  }
  if (options.accel_model == AccelModel::full)  // find_model_conflict: with the full gyro model
    return std::make_unique<RobustCalibrator<12, ReferenceErrorModel::kParams>>(options);
  const bool mag_estimated = options.mag_model != MagModel::none && options.reference == Reference::attitude;
  if (mag_estimated) return make_robust<ReferenceErrorModel::kDiagonalParams>(options);
  if (options.accel_model != AccelModel::none) return make_robust<ReferenceErrorModel::kAccelParams>(options);
  return make_robust<0>(options);
}

}  // namespace imucal::filter
