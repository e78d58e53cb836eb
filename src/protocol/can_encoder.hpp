// Writes the CAN frames a device following a CanLayout would send for one sample: every
// mapped signal quantised (raw = round((value / si_per_unit - offset) / factor), saturated to
// the field), the rolling counter set, unmapped signals zero. For `imucal sim` and tests.
#pragma once

#include <cstdint>
#include <vector>

#include "core/imu_sample.hpp"
#include "protocol/can_frame.hpp"
#include "protocol/can_layout.hpp"

namespace imucal::protocol {

class CanEncoder {
 public:
  explicit CanEncoder(CanLayout layout);

  // Appends one frame per layout message, in layout order. Returns the number appended.
  std::size_t encode(const ImuSample& sample, std::uint32_t counter,
                     std::vector<CanFdFrame>& out) const;

  const CanLayout& layout() const noexcept { return layout_; }

 private:
  CanLayout layout_;
};

}  // namespace imucal::protocol
