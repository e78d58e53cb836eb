// The robust calibrator estimating the accelerometer's offsets and scale factors with the gyro's,
// the magnetometer taken as perfect or not used (docs/robust_filter.md §4).
#include "robust_calibrator_impl.hpp"

namespace imucal::filter {

template class RobustCalibrator<3, ReferenceErrorModel::kAccelParams>;
template class RobustCalibrator<6, ReferenceErrorModel::kAccelParams>;
template class RobustCalibrator<12, ReferenceErrorModel::kAccelParams>;

}  // namespace imucal::filter
