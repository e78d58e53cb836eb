// The interface every wire-protocol decoder implements. Decoders turn what a transport
// delivers into timestamped SI measurements (ImuSample) and count everything they reject.
//
// Threading: a decoder is used by one thread at a time (its reader). Failure behaviour: never
// throws and never allocates while decoding; bad input is counted in counters(), never fatal.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "protocol/arrival_span.hpp"
#include "protocol/decoder_counters.hpp"
#include "protocol/sample_sink.hpp"

namespace imucal::protocol {

// How a transport must hand bytes to a decoder.
// A frame that carries no samples but matters to whoever talks to the device: a MAVLink
// HEARTBEAT or COMMAND_ACK, a WitMotion register reply. `payload` is valid during the call only.
struct LinkMessage {
  std::uint32_t id = 0;             // the protocol's message id
  std::uint8_t source_system = 0;   // MAVLink system and component id; 0 where none
  std::uint8_t source_component = 0;
  std::uint8_t version = 0;         // MAVLink 1 or 2; 0 where the protocol has none
  std::span<const std::uint8_t> payload;
};

// Receives the link messages a decoder verifies (Decoder::observe_link). Called on the
// decoder's thread, from inside feed(); must not throw.
class LinkObserver {
 public:
  virtual ~LinkObserver() = default;
  virtual void on_link_message(const LinkMessage& message) noexcept = 0;
};

enum class Framing : std::uint8_t {
  kStream,    // a byte stream (serial, file): any split, down to one byte per call
  kDatagram,  // one whole record per call (one hidraw report, one struct can_frame/canfd_frame)
};

class Decoder {
 public:
  virtual ~Decoder() = default;

  // Decodes `bytes`, calling sink.on_sample() for each measurement completed.
  // arrival: when the transport received these bytes (CLOCK_MONOTONIC or the capture's clock,
  // ns), one instant or spread over the time since the previous read (arrival_span.hpp). It
  // timestamps samples whose frames carry no time of their own.
  virtual void feed(std::span<const std::uint8_t> bytes, ArrivalSpan arrival,
                    SampleSink& sink) noexcept = 0;

  // End of input (file replay): decide on whatever is still buffered.
  virtual void finish(SampleSink& sink) noexcept = 0;

  // Forget partial frames and per-stream state (after a reconnect). Counters are kept.
  virtual void reset() noexcept = 0;

  virtual Framing framing() const noexcept = 0;

  const DecoderCounters& counters() const noexcept { return counters_; }

  // What the input offered that a user may choose between (the topics and instances of a
  // log, with their record counts), as a JSON array; empty for protocols with one stream.
  // May allocate: for `imucal decode --list`, not for the hot path.
  virtual nlohmann::json describe_sources() const;

  // Set when the input offers several streams of one kind and the options chose none (a bag
  // with two IMU topics): what there is and which option chooses. The caller must refuse the
  // input naming it, not guess. Empty for most protocols.
  virtual std::string_view choice_needed() const noexcept { return {}; }

  // Where to send the link messages this protocol has (none for most); null stops it.
  void observe_link(LinkObserver* observer) noexcept { link_observer_ = observer; }

  // Adds "records", and where there are any "first_time_s", "last_time_s" and "rate_hz", to
  // a describe_sources() row, from the first and last record times in microseconds.
  static void describe_records(nlohmann::json& row, std::uint64_t records, std::uint64_t first_us,
                               std::uint64_t last_us);

 protected:
  Decoder() = default;
  Decoder(const Decoder&) = default;
  Decoder& operator=(const Decoder&) = default;

  // For decoders of protocols with link messages: hands one to the observer, if any.
  void report_link_message(const LinkMessage& message) const noexcept {
    if (link_observer_ != nullptr) link_observer_->on_link_message(message);
  }

  DecoderCounters counters_;

 private:
  LinkObserver* link_observer_ = nullptr;
};

}  // namespace imucal::protocol
