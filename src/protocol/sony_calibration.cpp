#include "protocol/sony_calibration.hpp"

#include <cstdlib>

#include "protocol/byte_order.hpp"

namespace imucal::protocol {

bool SonyCalibration::parse(std::span<const std::uint8_t> report, bool grouped_gyro,
                            SonyCalibration& out) {
  if (report.size() < 35) return false;
  auto at = [&](std::size_t offset) { return static_cast<int>(bytes::load_i16_le(report.data() + offset)); };
  const int bias[3] = {at(1), at(3), at(5)};
  int plus[3], minus[3];
  for (std::size_t i = 0; i < 3; ++i) {
    plus[i] = grouped_gyro ? at(7 + 2 * i) : at(7 + 4 * i);
    minus[i] = grouped_gyro ? at(13 + 2 * i) : at(9 + 4 * i);
  }
  const int speed_2x = at(19) + at(21);
  out = {};
  for (std::size_t i = 0; i < 3; ++i) {
    // The driver no longer subtracts the bias (the firmware's is stale); neither do we.
    const int denom = std::abs(plus[i] - bias[i]) + std::abs(minus[i] - bias[i]);
    if (denom != 0 && speed_2x != 0) out.gyro[i] = {0.0, static_cast<double>(speed_2x) / denom};
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const int acc_plus = at(23 + 4 * i);
    const int acc_minus = at(25 + 4 * i);
    const int range_2g = acc_plus - acc_minus;
    if (range_2g != 0) {
      out.accel[i] = {static_cast<double>(acc_plus - range_2g / 2), 2.0 / range_2g};
    }
  }
  return true;
}

}  // namespace imucal::protocol
