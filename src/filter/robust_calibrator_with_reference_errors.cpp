// The robust calibrator estimating the references' errors with the gyro's (docs/robust_filter.md
// §4, §5), with the magnetometer's among them.
#include "robust_calibrator_impl.hpp"

namespace imucal::filter {

template class RobustCalibrator<3, ReferenceErrorModel::kDiagonalParams>;
template class RobustCalibrator<6, ReferenceErrorModel::kDiagonalParams>;
template class RobustCalibrator<12, ReferenceErrorModel::kDiagonalParams>;
template class RobustCalibrator<12, ReferenceErrorModel::kParams>;

}  // namespace imucal::filter
