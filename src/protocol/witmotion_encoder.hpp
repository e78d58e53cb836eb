// Writes WitMotion normal-protocol frames from samples, quantised as the device does
// (round to the nearest count, saturate at the int16 limits). For `imucal sim` and tests.
#pragma once

#include <cstdint>
#include <vector>

#include "core/imu_sample.hpp"
#include "protocol/witmotion_options.hpp"

namespace imucal::protocol {

class WitmotionEncoder {
 public:
  explicit WitmotionEncoder(const WitmotionOptions& options = {});

  // Appends a 0x51 frame if the sample has accel, 0x52 for gyro, 0x54 for mag (in that order).
  // The fourth value is the sample's temperature, or temperature_degC when it has none.
  // Returns the bytes appended.
  std::size_t encode(const ImuSample& sample, std::vector<std::uint8_t>& out,
                     double temperature_degC = 25.0) const;
  // Appends a 0x50 time frame for a Unix time (ns), as the device's RTC reports it.
  std::size_t encode_time(std::int64_t unix_time_ns, std::vector<std::uint8_t>& out) const;
  // Appends one frame of any type with the given four values.
  static std::size_t encode_frame(std::uint8_t type, const std::int16_t (&values)[4],
                                  std::vector<std::uint8_t>& out);

 private:
  WitmotionOptions options_;
};

}  // namespace imucal::protocol
