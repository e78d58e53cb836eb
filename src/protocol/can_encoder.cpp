#include "protocol/can_encoder.hpp"

#include <cmath>

namespace imucal::protocol {

CanEncoder::CanEncoder(CanLayout layout) : layout_(std::move(layout)) {}

std::size_t CanEncoder::encode(const ImuSample& sample, std::uint32_t counter,
                               std::vector<CanFdFrame>& out) const {
  for (const auto& msg : layout_.messages) {
    CanFdFrame f;
    f.can_id = msg.id | (msg.extended ? kCanEffFlag : 0u);
    f.len = std::max<std::uint8_t>(msg.min_length, 1);
    if (f.len > kCanMaxDataBytes && !is_canfd_length(f.len)) f.len = kCanFdMaxDataBytes;
    if (msg.counter) insert_bits(f.data, *msg.counter, counter);
    for (const auto& sig : msg.signals) {
      if (!sig.target) continue;
      const Vec3d& v = sig.target->sensor == 0 ? sample.gyro_radps
                       : sig.target->sensor == 1 ? sample.accel_mps2
                                                 : sample.mag_uT;
      const double physical = v[static_cast<std::size_t>(sig.target->axis)] / sig.si_per_unit;
      double raw = std::nearbyint((physical - sig.offset) / sig.factor);
      // Saturate to the field, as a device clips at its range.
      const double span = std::ldexp(1.0, sig.bits.length);
      const double lo = sig.is_signed ? -span / 2 : 0.0;
      const double hi = sig.is_signed ? span / 2 - 1 : span - 1;
      raw = std::isnan(raw) ? 0.0 : std::min(std::max(raw, lo), hi);
      const auto bits = raw < 0 ? static_cast<std::uint64_t>(static_cast<std::int64_t>(raw))
                                : static_cast<std::uint64_t>(raw);
      insert_bits(f.data, sig.bits, bits);
    }
    out.push_back(f);
  }
  return layout_.messages.size();
}

}  // namespace imucal::protocol
