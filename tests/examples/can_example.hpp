// CAN through the Bosch MM7.10 layout (protocols/can/bosch-mm7.json): our encoder's frames of
// each sample, shared by the SocketCAN records and the candump lines.
#pragma once

#include <functional>
#include <vector>

#include "example_stream.hpp"
#include "protocol/can_frame.hpp"
#include "protocol/can_layout.hpp"

namespace imucal::examples {

// The frames of one sample, for an example to write as its protocol carries them.
using CanFramesWriter = std::function<void(ExampleStream& e, const ImuSample& sample,
                                           const std::vector<protocol::CanFdFrame>& frames)>;

// An example through the layout: each sample as it carries it (its sensors only), encoded,
// its frames given to `write`; the layout named in the options and its quantisation.
ExampleStream can_layout_example(const char* label, int samples, const CanFramesWriter& write);

// Half a raw step of each mapped signal, in SI units, per sensor.
ExampleTolerance can_tolerance(const protocol::CanLayout& layout);

}  // namespace imucal::examples
