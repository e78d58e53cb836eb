// What MAVLink's IMU messages keep of a sample: the coarsest of them, SCALED_IMU, in mG,
// mrad/s and mgauss.
#pragma once

#include "example_stream.hpp"

namespace imucal::examples {

ExampleTolerance mavlink_tolerance();

}  // namespace imucal::examples
