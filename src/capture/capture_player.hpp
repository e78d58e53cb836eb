// The replay transport (the mock device): plays any capture imucal reads (capture_reader.hpp)
// through the same decoder a live transport would use, with the capture's own timing times a
// speed factor, or as fast as possible, optionally looping. Used by `imucal replay`, `imucal
// decode` and the daemon's replay devices.
//
// Pacing is driven by the caller's clock: play(elapsed) delivers what is due by `elapsed`, so
// that the daemon's event loop, a reader thread or a test with a synthetic clock all use it
// alike. The pacing clock is the transport's arrival time where the capture records one
// (imucal captures, candump logs, tlogs), else the samples' own time (sample CSV, raw dumps).
// It is made monotonic: a step back (a device rebooting) continues from the last due time, and
// a step forward of more than kMaxPacingGap counts as a discontinuity and is not waited for.
// Sample time_ns stays on the capture's clock; each loop adds the capture's span plus one
// sample period, so that sample times keep increasing.
//
// Raw byte dumps carry no arrival time: their bytes arrive as at `baud` (8N1, 10 bits a byte;
// the options key "baud", default 115200, is the player's and not passed to the decoder).
//
// Not thread-safe: one thread plays (progress() and the counters too). Construction throws;
// play() never throws for bad content (decoders count it; malformed sample CSV rows are counted
// in decoder_counters().malformed and skipped) unless `strict` asks for it.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "io/mapped_file.hpp"
#include "protocol/decoder_counters.hpp"
#include "protocol/sample_sink.hpp"

namespace imucal::capture {

struct CapturePlayerOptions {
  // auto | csv | mavlink | tlog | witmotion | candump | can | hid | hidrec (protocol_table()
  // names, plus "auto": recognised by content, and "hidrec": an imucal capture of HID reports).
  std::string protocol = "auto";
  // The device's protocol options object (layout, ranges, ...), may be null. Keys override
  // those of an imucal capture's header.
  nlohmann::json decoder_options;
  double speed = 1.0;  // capture seconds per second of `elapsed`; <= 0: as fast as possible
  bool loop = false;   // start again at the end; sample times keep increasing
  // Sample CSV only: a malformed row makes play() throw InputError("PATH:LINE: ...") instead
  // of being counted and skipped (`imucal replay` reports bad input; the daemon goes on).
  bool strict = false;
  // map: the file is mapped (imucal replay); copy: read into memory at open, so that the file
  // truncated or replaced while it plays changes nothing (the daemon's replay device)
  io::FileAccess access = io::FileAccess::map;
};

class CapturePlayer {
 public:
  // A step forward of the pacing clock beyond this is not waited for.
  static constexpr std::chrono::nanoseconds kMaxPacingGap = std::chrono::seconds(10);

  // Throws InputError (unreadable file, unknown format, with the path) or ConfigError (bad
  // options, naming the key).
  CapturePlayer(const std::string& path, const CapturePlayerOptions& options);
  ~CapturePlayer();
  CapturePlayer(CapturePlayer&&) noexcept;
  CapturePlayer& operator=(CapturePlayer&&) noexcept;
  CapturePlayer(const CapturePlayer&) = delete;
  CapturePlayer& operator=(const CapturePlayer&) = delete;

  // Delivers to `sink`, in order, every sample due by `elapsed` (time since play started, on
  // the caller's clock: sample capture time minus first capture time, divided by speed), at
  // most max_samples per call. Returns the elapsed time at which the next sample is due
  // (<= elapsed if it stopped at max_samples), or nullopt at the end of the capture (never when
  // looping, unless the capture holds no sample at all). With speed <= 0 everything is due at
  // once. Never throws for bad content (decoders count it), except as `strict` says.
  std::optional<std::chrono::nanoseconds> play(std::chrono::nanoseconds elapsed,
                                               protocol::SampleSink& sink,
                                               std::size_t max_samples = 4096);

  // The decoder's counters; for the sample CSV: bytes, frames (rows), samples and malformed.
  const protocol::DecoderCounters& decoder_counters() const;
  std::uint64_t bytes_read() const;  // file bytes consumed, over all loops
  std::uint64_t samples() const;     // samples delivered to sinks
  std::uint64_t loops() const;       // times the capture started again
  double progress() const;           // 0..1 through the file (the current loop)
  std::string_view protocol() const; // the resolved protocol name (protocol_table())
  // The record-level format behind it ("imucal capture", "sample CSV", ...).
  std::string_view format() const;
  // imucal captures: 1 if the last record was cut off (a capture killed while written).
  std::uint64_t truncated_records() const;
  // What the input offered to choose from so far (Decoder::describe_sources()).
  nlohmann::json sources() const;
  // Decoder::choice_needed(): the input must be refused until an option chooses.
  std::string_view choice_needed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imucal::capture
