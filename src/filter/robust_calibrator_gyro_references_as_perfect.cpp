// The robust calibrator with the references taken as perfect (docs/robust_filter.md §3).
#include "robust_calibrator_impl.hpp"

namespace imucal::filter {

template class RobustCalibrator<3, 0>;
template class RobustCalibrator<6, 0>;
template class RobustCalibrator<12, 0>;

}  // namespace imucal::filter
