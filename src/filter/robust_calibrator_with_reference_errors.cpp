// The robust calibrator estimating the references' errors with the gyro's (docs/robust_filter.md
// §4, §5). The scale-only model with them is beside the models without them.
#include "robust_calibrator_impl.hpp"

namespace imucal::filter {

template class RobustCalibrator<6, ReferenceErrorModel::kDiagonalParams>;
template class RobustCalibrator<12, ReferenceErrorModel::kDiagonalParams>;
template class RobustCalibrator<12, ReferenceErrorModel::kParams>;

}  // namespace imucal::filter
