// The skeleton's example stream (see tests/examples/example_stream.hpp): what a new protocol's
// tests/examples/NAME_example.cpp looks like. Registered as "skeleton" only in the skeleton's
// test, since the skeleton is not a row of the table.
#pragma once

#include <cstdint>

#include "example_stream.hpp"

namespace imucal::examples {

// One frame of the skeleton's format (skeleton_decoder.hpp): gyro x, y, z and accel x, y, z
// in counts.
Bytes skeleton_frame(const std::int16_t (&counts)[6]);

}  // namespace imucal::examples
