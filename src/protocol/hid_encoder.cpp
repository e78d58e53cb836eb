#include "protocol/hid_encoder.hpp"

#include <cmath>

namespace imucal::protocol {

HidEncoder::HidEncoder(HidLayout layout) : layout_(std::move(layout)) {}

std::vector<std::uint8_t> HidEncoder::encode(const ImuSample& s, std::int64_t device_time_ns) const {
  std::vector<std::uint8_t> report(std::max<std::size_t>(layout_.min_length, 1), 0);
  if (layout_.report_id) report[0] = *layout_.report_id;
  const Vec3d* in[3] = {&s.gyro_radps, &s.accel_mps2, &s.mag_uT};
  for (std::size_t k = 0; k < 3; ++k) {
    const HidLayout::Sensor& sensor = layout_.sensors[k];
    if (!sensor.present) continue;
    for (std::size_t a = 0; a < 3; ++a) {
      const HidLayout::Field& f = sensor.axes[a].field;
      const double bits = 8.0 * static_cast<double>(field_bytes(f.type));
      const double lo = field_signed(f.type) ? -std::ldexp(1.0, static_cast<int>(bits) - 1) : 0.0;
      const double hi = field_signed(f.type) ? std::ldexp(1.0, static_cast<int>(bits) - 1) - 1
                                             : std::ldexp(1.0, static_cast<int>(bits)) - 1;
      double raw = std::nearbyint((*in[k])[a] / (sensor.si_per_count * sensor.axes[a].sign));
      raw = std::isnan(raw) ? 0.0 : std::min(std::max(raw, lo), hi);
      write_field(report.data(), f, static_cast<std::int64_t>(raw));
    }
  }
  if (layout_.timestamp.present) {
    const auto& t = layout_.timestamp;
    const std::int64_t ticks = device_time_ns / t.tick_ns_num * t.tick_ns_den +
                               device_time_ns % t.tick_ns_num * t.tick_ns_den / t.tick_ns_num;
    write_field(report.data(), t.field, ticks);  // truncated to the field: the counter wraps
  }
  return report;
}

}  // namespace imucal::protocol
