#include "skeleton_decoder.hpp"

#include <cstring>

#include "protocol/byte_order.hpp"

namespace imucal::protocol {

std::uint8_t skeleton_checksum(const std::uint8_t* frame) noexcept {
  unsigned sum = 0;
  for (std::size_t i = 0; i + 1 < SkeletonDecoder::kFrameBytes; ++i) sum += frame[i];
  return static_cast<std::uint8_t>(sum & 0xFFu);
}

// The window holds one frame: this protocol needs no look-ahead.
SkeletonDecoder::SkeletonDecoder() : StreamDecoder(kFrameBytes) {}

ParseResult SkeletonDecoder::parse(const Window& w, SampleSink& sink) noexcept {
  const std::uint8_t* p = w.data();
  const std::size_t n = w.size();
  // 1. Not at a sync byte: drop everything up to the next one (counted as a resync).
  if (p[0] != kSync) {
    const void* next = std::memchr(p + 1, kSync, n - 1);
    return ParseResult::bad(next ? static_cast<std::size_t>(static_cast<const std::uint8_t*>(next) - p)
                                 : n);
  }
  // 2. Reject what cannot be this protocol as early as possible, one byte at a time, so that a
  //    false sync byte in noise costs little.
  if (n < 2) return ParseResult::need_more();
  if (p[1] != kFrameBytes) return ParseResult::bad(1);
  if (n < kFrameBytes) return ParseResult::need_more();
  // 3. The checksum decides; a failure drops only the sync byte, so that a real frame starting
  //    inside this one is still found.
  if (skeleton_checksum(p) != p[kFrameBytes - 1]) {
    ++counters_.checksum_errors;
    return ParseResult::bad(1);
  }
  // 4. The sample, in SI units, timed at the arrival of the frame's last byte.
  ImuSample s;
  for (int i = 0; i < 3; ++i) {
    s.gyro_radps[i] = bytes::load_i16_le(p + 2 + 2 * i) * kGyroRadpsPerCount;
    s.accel_mps2[i] = bytes::load_i16_le(p + 8 + 2 * i) * kAccelMps2PerCount;
  }
  s.present = ImuSample::kGyro | ImuSample::kAccel;
  s.time_ns = w.arrival_ns(kFrameBytes);
  ++counters_.samples;
  sink.on_sample(s);
  return ParseResult::frame(kFrameBytes);
}

}  // namespace imucal::protocol
