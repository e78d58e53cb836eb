// Base of the byte-stream decoders. Owns the one buffer a frame split across reads needs, the
// resync bookkeeping and the counters; a protocol fills in one hook, parse(), that looks at the
// start of a window and answers frame / bad / need-more (see parse_result.hpp).
//
// Whole frames inside one read are parsed in place (no copy); only a frame straddling two reads
// is assembled in the buffer, which is allocated once at construction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "protocol/decoder.hpp"
#include "protocol/parse_result.hpp"

namespace imucal::protocol {

class StreamDecoder : public Decoder {
 public:
  void feed(std::span<const std::uint8_t> bytes, ArrivalSpan arrival,
            SampleSink& sink) noexcept final;
  void finish(SampleSink& sink) noexcept final;
  void reset() noexcept final;
  Framing framing() const noexcept final { return Framing::kStream; }

  // The longest window parse() may ask to see before it must decide (bytes).
  std::size_t window_capacity() const noexcept { return capacity_; }

 protected:
  // What parse() sees: the bytes from a candidate frame start, whether more can ever come, and
  // when each part arrived. Bytes before `split` came with earlier reads (the last of them at
  // early_ns); the rest are this read's, starting `read_offset` bytes into it.
  class Window {
   public:
    Window(std::span<const std::uint8_t> bytes, bool at_end, std::size_t split,
           std::int64_t early_ns, std::size_t read_offset, std::size_t read_size,
           ArrivalSpan read) noexcept
        : bytes_(bytes),
          at_end_(at_end),
          split_(split),
          early_ns_(early_ns),
          read_offset_(read_offset),
          read_size_(read_size),
          read_(read) {}

    std::span<const std::uint8_t> bytes() const noexcept { return bytes_; }
    std::size_t size() const noexcept { return bytes_.size(); }
    const std::uint8_t* data() const noexcept { return bytes_.data(); }
    std::uint8_t operator[](std::size_t i) const noexcept { return bytes_[i]; }
    // True at finish(): no byte will follow, so parse() must decide with what it has.
    bool at_end() const noexcept { return at_end_; }
    // Arrival time of the byte just before `frame_end` (ns), spread over its read.
    std::int64_t arrival_ns(std::size_t frame_end) const noexcept {
      return frame_end <= split_ ? early_ns_
                                 : read_.at(read_offset_ + (frame_end - split_), read_size_);
    }

   private:
    std::span<const std::uint8_t> bytes_;
    bool at_end_;
    std::size_t split_;
    std::int64_t early_ns_;
    std::size_t read_offset_;
    std::size_t read_size_;
    ArrivalSpan read_;
  };

  // window_capacity: the longest frame plus any look-ahead parse() needs (bytes).
  explicit StreamDecoder(std::size_t window_capacity);

  // The hook. Contract: window.size() >= 1; kFrame/kBad sizes are in [1, window.size()];
  // kNeedMore only while window.size() < window_capacity(). Counts protocol-specific
  // counters (checksum_errors, oversize, unknown_messages, ...) itself; frames, resyncs and
  // discarded_bytes are counted here. Never throws.
  virtual ParseResult parse(const Window& window, SampleSink& sink) noexcept = 0;

  // Protocol state to forget on reset() (partial multi-frame groups, time bases).
  virtual void on_reset() noexcept {}

 private:
  // Applies one parse() answer; returns bytes consumed, or 0 for need-more.
  std::size_t step(const Window& window, SampleSink& sink) noexcept;

  std::size_t capacity_;
  std::unique_ptr<std::uint8_t[]> pending_;
  std::size_t pending_size_ = 0;
  std::int64_t pending_arrival_ns_ = 0;  // of the buffer's last byte
  bool discarding_ = false;
};

}  // namespace imucal::protocol
