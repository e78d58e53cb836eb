// Decoder for SocketCAN records (Framing::kDatagram): each feed() is one struct can_frame
// (16 bytes) or struct canfd_frame (72 bytes) as read from a CAN_RAW socket; samples are
// stamped with the read's arrival time (SO_TIMESTAMP, ideally). See can_signal_decoder.hpp.
#pragma once

#include "protocol/can_signal_decoder.hpp"
#include "protocol/decoder.hpp"

namespace imucal::protocol {

class CanDecoder final : public Decoder {
 public:
  explicit CanDecoder(CanLayout layout);

  // A record of another size is counted as malformed; len beyond 8 (classic) or an invalid
  // FD length as oversize.
  void feed(std::span<const std::uint8_t> record, ArrivalSpan arrival,
            SampleSink& sink) noexcept override;
  void feed_frame(const CanFdFrame& frame, std::int64_t arrival_ns, SampleSink& sink) noexcept;
  void finish(SampleSink&) noexcept override {}
  void reset() noexcept override { signals_.reset(); }
  Framing framing() const noexcept override { return Framing::kDatagram; }

 private:
  CanSignalDecoder signals_;
};

}  // namespace imucal::protocol
