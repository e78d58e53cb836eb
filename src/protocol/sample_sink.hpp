// Where decoders deliver measurements. A virtual call per sample (not per byte), so that the
// pipeline's ring, a test vector or `imucal decode`'s CSV writer can all sit behind a decoder.
#pragma once

#include "core/imu_sample.hpp"

namespace imucal::protocol {

class SampleSink {
 public:
  virtual ~SampleSink() = default;
  // Called on the decoding thread, once per sample, in stream order. Must not throw.
  virtual void on_sample(const ImuSample& sample) = 0;
};

}  // namespace imucal::protocol
