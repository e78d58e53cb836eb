// Decoder for the WitMotion normal protocol (see witmotion_frame.hpp). Emits one sample per
// 0x51 (accel), 0x52 (gyro) and 0x54 (mag) frame, each with only that sensor present. A
// register-read reply (0x5F) goes to the link observer, if any.
//
// The 8-bit sum lets about 1 in 4096 random `0x55, type` pairs pass; to keep such a false frame
// from swallowing a real one that starts inside it, a frame overlapping another valid frame is
// accepted only when it is chained to the next frame (back to back), else the later one wins.
#pragma once

#include <cstdint>

#include "protocol/stream_decoder.hpp"
#include "protocol/witmotion_options.hpp"

namespace imucal::protocol {

class WitmotionDecoder final : public StreamDecoder {
 public:
  explicit WitmotionDecoder(const WitmotionOptions& options = {});

 private:
  ParseResult parse(const Window& window, SampleSink& sink) noexcept override;
  void on_reset() noexcept override;
  void decode(const std::uint8_t* frame, std::int64_t arrival_ns, SampleSink& sink) noexcept;

  WitmotionOptions options_;
  double accel_mps2_per_count_;
  double gyro_radps_per_count_;
  std::int64_t device_time_ns_ = 0;
  bool have_device_time_ = false;
};

}  // namespace imucal::protocol
