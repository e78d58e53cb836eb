// A transport reader: opens a device, reads what it delivers, feeds the device's decoder and
// pushes the samples into that device's ring. It only decodes and pushes; the worker does the
// rest. When the device goes away (EOF, EIO, unplug) the reader marks itself `waiting` and
// retries with backoff (first retry after 250 ms, doubling to 5 s), re-finding the device by
// path or USB identity; the decoder is reset so that no frame spans the gap.
//
// Threading: every member runs on the io_context's thread, which is the ring's only producer.
// Failure behaviour: never throws after construction; errors are counted and kept in
// last_error(). The constructor throws ConfigError for options the decoder rejects.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <system_error>

#include "core/asio.hpp"
#include "transport/device_config.hpp"
#include "core/rate_limited_log.hpp"
#include "pipeline/sample_ring.hpp"
#include "protocol/decoder.hpp"
#include "transport/device_configurer.hpp"

namespace imucal::transport {

enum class ReaderState { connected, waiting, error };
std::string_view to_string(ReaderState state);

class Reader {
 public:
  // `decoder` decodes what the device delivers (null for transports that decode themselves).
  Reader(asio::io_context& io, const transport::DeviceConfig& device, SampleRing& ring,
         std::unique_ptr<protocol::Decoder> decoder);
  virtual ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Opens the device now (or schedules the first retry) and starts reading.
  void start();
  // Closes the device and cancels retries; no sample is pushed after it returns.
  void stop();

  ReaderState state() const { return state_; }
  const std::string& last_error() const { return last_error_; }
  std::uint64_t reconnects() const { return reconnects_; }
  std::uint64_t read_errors() const { return read_errors_; }
  virtual const protocol::DecoderCounters& decoder_counters() const { return decoder_->counters(); }
  // What the decoder has seen on the link (Decoder::describe_sources()), for `status`.
  virtual nlohmann::json decoder_sources() const;
  // Decoder::choice_needed(): set while the input waits for an option to choose its stream.
  virtual std::string choice_needed() const {
    return decoder_ ? std::string(decoder_->choice_needed()) : std::string();
  }
  // True once a reader has delivered everything it ever will (a replay at its end).
  bool ended() const { return ended_; }
  const transport::DeviceConfig& device() const { return device_; }
  // Transport-specific facts for `status` (e.g. the node a match resolved to); may be empty.
  virtual nlohmann::json details() const { return nlohmann::json::object(); }
  // What asks this device for its stream (device_configurer.hpp); null when nothing does.
  const DeviceConfigurer* configurer() const { return configurer_.get(); }
  DeviceConfigurer* configurer() { return configurer_.get(); }

 protected:
  // Opens the device; an error (or throwing nothing and returning an error_code) means
  // "not there now": the reader waits and retries. `what` receives a message for status.
  virtual std::error_code open(std::string& what) = 0;
  // Starts the asynchronous read loop on the opened device.
  virtual void start_reading() = 0;
  virtual void close() = 0;
  // A device that can never come back (an inherited descriptor that reached EOF).
  virtual bool can_reopen() const { return true; }

  // For subclasses: bytes (stream) or one record (datagram) arrived now, or over `arrival`.
  void deliver(std::span<const std::uint8_t> bytes);
  void deliver(std::span<const std::uint8_t> bytes, protocol::ArrivalSpan arrival);
  // The device was lost or a read failed; closes and schedules a reopen.
  void lost(const std::string& what);
  // Reading stopped for good: no retries (e.g. a replay at its end).
  void finished(const std::string& what);
  bool stopping() const { return stopping_; }
  protocol::Decoder& decoder() { return *decoder_; }
  // For readers that can write to their device: the configurer that may (or null). It sees
  // the decoder's link messages and samples, and is told when the device comes and goes.
  void attach_configurer(std::unique_ptr<DeviceConfigurer> configurer);
  asio::io_context& io() { return io_; }
  SampleRing& ring() { return ring_; }

  static std::int64_t monotonic_now_ns();

 private:
  class RingSink;
  void try_open();
  void schedule_retry();

  asio::io_context& io_;
  transport::DeviceConfig device_;
  SampleRing& ring_;
  std::unique_ptr<protocol::Decoder> decoder_;
  std::unique_ptr<RingSink> sink_;
  std::unique_ptr<DeviceConfigurer> configurer_;  // destroyed before the decoder it observes
  asio::steady_timer retry_timer_;
  std::chrono::milliseconds backoff_{250};
  ReaderState state_ = ReaderState::waiting;
  std::string last_error_;
  std::uint64_t reconnects_ = 0;
  std::uint64_t read_errors_ = 0;
  bool ever_connected_ = false;
  bool ended_ = false;
  imucal::RateLimitedLog log_;
  bool stopping_ = false;
};

// The reader for `device.transport` (serial, hidraw, socketcan, replay).
std::unique_ptr<Reader> make_reader(asio::io_context& io, const transport::DeviceConfig& device,
                                    SampleRing& ring);

}  // namespace imucal::transport
