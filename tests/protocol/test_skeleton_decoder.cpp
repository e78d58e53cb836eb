// The skeleton decoder (protocols/skeleton/): the tests a new protocol's decoder starts from.
// Frames are written here byte by byte after the format in skeleton_decoder.hpp, not by an
// encoder of the project's.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "protocol/function_sink.hpp"
#include "skeleton_decoder.hpp"
#include "skeleton_example.hpp"

namespace imucal::protocol {
namespace {

std::vector<std::uint8_t> frame(std::int16_t gx, std::int16_t gy, std::int16_t gz,
                                std::int16_t ax, std::int16_t ay, std::int16_t az) {
  return examples::skeleton_frame({gx, gy, gz, ax, ay, az});
}

struct Decoded {
  std::vector<ImuSample> samples;
  DecoderCounters counters;
};

Decoded decode(const std::vector<std::uint8_t>& bytes, std::size_t chunk) {
  SkeletonDecoder decoder;
  Decoded out;
  FunctionSink sink([&](const ImuSample& s) { out.samples.push_back(s); });
  for (std::size_t i = 0; i < bytes.size(); i += chunk) {
    const std::size_t n = std::min(chunk, bytes.size() - i);
    decoder.feed(std::span(bytes).subspan(i, n), ArrivalSpan(static_cast<std::int64_t>(i)), sink);
  }
  decoder.finish(sink);
  out.counters = decoder.counters();
  return out;
}

// Its example stream (skeleton_example.cpp), as a protocol of the table has one in
// tests/examples/, decodes to the samples it was written from.
TEST(skeleton_decoder, its_example_stream_decodes_to_the_samples_written) {
  const std::vector<examples::ExampleStream> streams = examples::example_streams("skeleton", 50);
  ASSERT_EQ(streams.size(), 1u);
  const examples::ExampleStream& e = streams[0];
  const Decoded d = decode(e.bytes, 64);
  ASSERT_EQ(d.samples.size(), e.expected.size());
  for (std::size_t i = 0; i < e.expected.size(); ++i) {
    EXPECT_EQ(d.samples[i].present, e.expected[i].present) << i;
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(d.samples[i].gyro_radps[k], e.expected[i].gyro_radps[k], e.tolerance.gyro_radps) << i;
      EXPECT_NEAR(d.samples[i].accel_mps2[k], e.expected[i].accel_mps2[k], e.tolerance.accel_mps2) << i;
    }
  }
  EXPECT_EQ(d.counters.checksum_errors, 0u);
}

TEST(skeleton_decoder, a_frame_gives_one_sample_in_si_units) {
  // GIVEN one frame of gyro (1, -2, 3) rad/s and accel (0, 0, 9.806) m/s²
  const auto f = frame(1000, -2000, 3000, 0, 0, 9806);
  // WHEN it arrives whole, or a byte at a time
  for (const std::size_t chunk : {f.size(), std::size_t{1}}) {
    const Decoded d = decode(f, chunk);
    // THEN one sample with both sensors, scaled
    ASSERT_EQ(d.samples.size(), 1u) << "chunk " << chunk;
    EXPECT_EQ(d.samples[0].present, ImuSample::kGyro | ImuSample::kAccel);
    EXPECT_DOUBLE_EQ(d.samples[0].gyro_radps[1], -2.0);
    EXPECT_DOUBLE_EQ(d.samples[0].accel_mps2[2], 9.806);
    EXPECT_EQ(d.counters.frames, 1u);
  }
}

TEST(skeleton_decoder, noise_and_a_bad_checksum_are_skipped_and_counted) {
  // GIVEN noise with false sync bytes, a frame with a wrong checksum, then two good frames
  std::vector<std::uint8_t> bytes = {0x00, 0xA5, 0x03, 0xA5, 0xFF};
  auto corrupt = frame(1, 1, 1, 1, 1, 1);
  corrupt.back() ^= 0x55;
  bytes.insert(bytes.end(), corrupt.begin(), corrupt.end());
  for (int k = 0; k < 2; ++k) {
    const auto f = frame(static_cast<std::int16_t>(k), 0, 0, 0, 0, 1000);
    bytes.insert(bytes.end(), f.begin(), f.end());
  }
  // WHEN decoded in pieces of 7 bytes
  const Decoded d = decode(bytes, 7);
  // THEN exactly the two good frames come out; the bad checksum is counted, nothing invented
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_DOUBLE_EQ(d.samples[1].gyro_radps[0], 0.001);
  EXPECT_EQ(d.counters.checksum_errors, 1u);
  EXPECT_GT(d.counters.discarded_bytes, 0u);
}

TEST(skeleton_decoder, a_frame_cut_at_the_end_gives_nothing) {
  auto f = frame(5, 5, 5, 5, 5, 5);
  f.resize(f.size() - 3);
  const Decoded d = decode(f, f.size());
  EXPECT_TRUE(d.samples.empty());
  EXPECT_EQ(d.counters.frames, 0u);
}

}  // namespace
}  // namespace imucal::protocol
