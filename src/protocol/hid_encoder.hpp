// Writes HID input reports following a HidLayout from samples, as the device would send them:
// counts at the layout's nominal scale (rounded, saturated to the field), the tick counter
// (modulo its width) for the device time, everything else zero. For `imucal sim` and tests.
#pragma once

#include <cstdint>
#include <vector>

#include "core/imu_sample.hpp"
#include "protocol/hid_layout.hpp"

namespace imucal::protocol {

class HidEncoder {
 public:
  explicit HidEncoder(HidLayout layout);

  // One report of max(min_length, report_length) bytes; device_time_ns is the sensor clock.
  std::vector<std::uint8_t> encode(const ImuSample& sample, std::int64_t device_time_ns) const;

  const HidLayout& layout() const noexcept { return layout_; }

 private:
  HidLayout layout_;
};

}  // namespace imucal::protocol
