// The mock device: plays a capture file (capture/capture_player.hpp) into the device's ring with
// the capture's own timing × speed, or as fast as the ring drains (speed 0), optionally
// looping. Unlike a live device it never drops: it pushes only what the ring has room for.
// At the end of a capture that does not loop it reports ended() and stays `waiting`.
#pragma once

#include <chrono>
#include <memory>

#include "transport/reader.hpp"

namespace imucal::capture {
class CapturePlayer;
}

namespace imucal::transport {

class ReplayReader final : public Reader {
 public:
  ReplayReader(asio::io_context& io, const transport::DeviceConfig& device, SampleRing& ring);
  ~ReplayReader() override;
  const protocol::DecoderCounters& decoder_counters() const override;
  nlohmann::json decoder_sources() const override;
  std::string choice_needed() const override;
  nlohmann::json details() const override;

 private:
  class PushSink;
  std::error_code open(std::string& what) override;
  void start_reading() override;
  void close() override;
  void play_due();

  std::unique_ptr<capture::CapturePlayer> player_;
  std::unique_ptr<PushSink> sink_;
  asio::steady_timer timer_;
  std::chrono::steady_clock::time_point started_{};
  protocol::DecoderCounters no_counters_{};
};

}  // namespace imucal::transport
