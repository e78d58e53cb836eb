// MAVLink and .tlog garbage: start-marker-free garbage and decoys (frames cut short, oversize
// length claims) between our encoder's frames (test_garbage_streams.cpp).
#pragma once

#include "example_stream.hpp"
#include "garbage_support.hpp"
#include "mavlink_example.hpp"

namespace imucal::garbage {

struct MavlinkStream {
  Bytes stream, clean;
  std::vector<std::uint8_t> real;  // per byte: inside a real frame (or .tlog record)
  std::vector<ImuSample> expected;
  std::size_t garbage = 0;         // bytes outside real frames (garbage and decoys)
  std::size_t runs = 0;            // maximal runs of such bytes
  std::size_t truncated = 0;       // decoys that must fail their CRC
  std::size_t oversize = 0;        // decoys claiming more than the message's maximum length
};

// Builds a MAVLink stream, or with tlog a .tlog (8-byte big-endian time in us before each
// packet); the record times avoid start-marker bytes, so that only the packet's own marker can
// align the reader.
MavlinkStream build_mavlink(Rng& rng, bool tlog);

void expect_mavlink_counters(const MavlinkStream& m, const Outcome& run);

// MAVLink frames, raw (mavlink) or in tlog records (tlog), through `Decoder`.
template <typename Decoder>
void run_mavlink_garbage(const char* name, std::uint64_t seed, bool tlog) {
  Rng rng(seed);
  const MavlinkStream m = build_mavlink(rng, tlog);
  ASSERT_GT(m.truncated, m.expected.size() / 20);
  ASSERT_GT(m.oversize, m.expected.size() / 40);
  Decoder clean_decoder;
  const std::vector<ImuSample> clean = decode_clean(clean_decoder, m.clean);
  Decoder decoder;
  const Outcome run = feed_stream(decoder, m.stream, rng);
  report(name, m.stream.size(), m.expected.size(), m.garbage, run);
  expect_samples(run, m.expected, clean, tolerance_of(examples::mavlink_tolerance()), true);
  expect_mavlink_counters(m, run);
}

}  // namespace imucal::garbage
