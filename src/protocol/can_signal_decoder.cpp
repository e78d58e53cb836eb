#include "protocol/can_signal_decoder.hpp"

namespace imucal::protocol {

CanSignalDecoder::CanSignalDecoder(CanLayout layout)
    : layout_(std::move(layout)), slots_(layout_.messages.size()) {}

void CanSignalDecoder::reset() noexcept {
  for (auto& s : slots_) s = {};
  staged_ = {};
}

void CanSignalDecoder::decode(const CanFdFrame& frame, std::int64_t time_ns, SampleSink& sink,
                              DecoderCounters& counters) noexcept {
  if ((frame.can_id & (kCanErrFlag | kCanRtrFlag)) != 0) {
    ++counters.unknown_messages;
    return;
  }
  const bool extended = (frame.can_id & kCanEffFlag) != 0;
  const std::uint32_t id = frame.can_id & (extended ? kCanEffMask : kCanSffMask);
  std::size_t index = 0;
  while (index < layout_.messages.size() &&
         (layout_.messages[index].id != id || layout_.messages[index].extended != extended)) {
    ++index;
  }
  if (index == layout_.messages.size()) {
    ++counters.unknown_messages;
    return;
  }
  const CanLayout::Message& msg = layout_.messages[index];
  if (frame.len < msg.min_length) {
    ++counters.malformed;
    return;
  }

  std::uint32_t counter = 0;
  if (msg.counter) counter = static_cast<std::uint32_t>(extract_bits(frame.data, *msg.counter));
  bool dropped = false;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    // Another cycle started before this group completed: its samples do not belong together.
    if (slots_[i].have && ((msg.counter && slots_[i].counter != counter) ||
                           (!msg.counter && i == index))) {
      dropped = true;
    }
  }
  if (dropped && layout_.publish == CanLayout::Publish::kWhenComplete) {
    ++counters.sequence_errors;
    reset();
  }

  for (const auto& sig : msg.signals) {
    if (!sig.target) continue;
    const std::uint64_t raw = extract_bits(frame.data, sig.bits);
    const double value = sig.is_signed ? static_cast<double>(sign_extend(raw, sig.bits.length))
                                       : static_cast<double>(raw);
    const double si = (value * sig.factor + sig.offset) * sig.si_per_unit;
    Vec3d* v = sig.target->sensor == 0 ? &staged_.gyro_radps
               : sig.target->sensor == 1 ? &staged_.accel_mps2
                                         : &staged_.mag_uT;
    (*v)[static_cast<std::size_t>(sig.target->axis)] = si;
  }
  slots_[index].have = true;
  slots_[index].counter = counter;

  if (layout_.publish == CanLayout::Publish::kWhenComplete) {
    for (const auto& s : slots_) {
      if (!s.have) return;
    }
  }
  staged_.present = layout_.sensors;
  staged_.time_ns = time_ns;
  ++counters.samples;
  sink.on_sample(staged_);
  if (layout_.publish == CanLayout::Publish::kWhenComplete) reset();
}

}  // namespace imucal::protocol
