// A skeleton to copy when adding a protocol: the smallest complete byte-stream decoder, built
// and tested with the others (tests/protocol/test_skeleton_decoder.cpp) but not in the
// protocol table, so no device can name it. protocols/skeleton/README.md lists the steps.
//
// Its made-up frame, 16 bytes, little-endian:
//   0      0xA5            sync
//   1      0x10            length of the whole frame
//   2..7   int16 × 3       gyro x, y, z, 1 count = 0.001 rad/s
//   8..13  int16 × 3       accel x, y, z, 1 count = 0.001 m/s²
//   14     uint8           reserved (0)
//   15     uint8           sum of bytes 0..14, modulo 256
// Each frame is one sample with gyro and accelerometer present, timed at its arrival.
#pragma once

#include <cstdint>

#include "protocol/stream_decoder.hpp"

namespace imucal::protocol {

class SkeletonDecoder final : public StreamDecoder {
 public:
  static constexpr std::uint8_t kSync = 0xA5;
  static constexpr std::size_t kFrameBytes = 16;
  static constexpr double kGyroRadpsPerCount = 0.001;
  static constexpr double kAccelMps2PerCount = 0.001;

  SkeletonDecoder();

 private:
  // The one hook: look at the start of the window and answer frame, bad or need-more. A
  // protocol with state across frames (time bases, multi-frame groups) also overrides
  // on_reset(), which runs when the stream restarts (a replug).
  ParseResult parse(const Window& window, SampleSink& sink) noexcept override;
};

// The frame's checksum: the sum of its first 15 bytes, modulo 256.
std::uint8_t skeleton_checksum(const std::uint8_t* frame) noexcept;

}  // namespace imucal::protocol
