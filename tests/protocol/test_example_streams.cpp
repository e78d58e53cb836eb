// The example streams (tests/examples/): every row of the protocol table has one, and its
// decoder gives what the example says, fed whole and split anywhere. A new row fails here
// until tests/examples/NAME_example.cpp registers its stream.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "decoder_test_util.hpp"
#include "example_stream.hpp"
#include "protocol/protocol_descriptor.hpp"

namespace {

namespace ex = imucal::examples;
namespace p = imucal::protocol;
using imucal::ImuSample;

std::vector<std::string> table_rows() {
  std::vector<std::string> names;
  for (const p::ProtocolDescriptor& row : p::protocol_table()) names.emplace_back(row.name);
  return names;
}

bool near(const imucal::Vec3d& a, const imucal::Vec3d& b, double tolerance) {
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(std::abs(a[i] - b[i]) <= tolerance)) return false;
  }
  return true;
}

p::test::Decoded decode_example(const std::string& protocol, const ex::ExampleStream& e) {
  const auto decoder = p::make_decoder(protocol, e.options);
  p::test::Decoded out;
  p::FunctionSink sink([&](const ImuSample& s) { out.samples.push_back(s); });
  if (!e.bytes.empty()) decoder->feed(e.bytes, 0, sink);
  for (std::size_t i = 0; i < e.records.size(); ++i) {
    decoder->feed(e.records[i], static_cast<std::int64_t>(i) * 5'000'000, sink);
  }
  decoder->finish(sink);
  out.counters = decoder->counters();
  return out;
}

class example_streams : public ::testing::TestWithParam<std::string> {};

TEST_P(example_streams, every_row_of_the_table_has_one_that_decodes_as_it_says) {
  const std::string protocol = GetParam();
  const std::vector<ex::ExampleStream> examples = ex::example_streams(protocol, 40);
  ASSERT_FALSE(examples.empty()) << "no example stream for the protocol \"" << protocol
                                 << "\": tests/examples/" << protocol << "_example.cpp registers it";
  const bool stream = p::find_protocol(protocol)->framing == p::Framing::kStream;
  for (const ex::ExampleStream& e : examples) {
    SCOPED_TRACE(e.label);
    EXPECT_EQ(stream, !e.bytes.empty());
    EXPECT_EQ(stream, e.records.empty());
    const p::test::Decoded d = decode_example(protocol, e);
    ASSERT_EQ(d.samples.size(), e.expected.size());
    constexpr std::uint8_t kSensors = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
    for (std::size_t i = 0; i < e.expected.size(); ++i) {
      const ImuSample& got = d.samples[i];
      const ImuSample& want = e.expected[i];
      ASSERT_EQ(got.present & kSensors, want.present & kSensors) << "sample " << i;
      if (want.has_gyro()) {
        EXPECT_TRUE(near(got.gyro_radps, want.gyro_radps, e.tolerance.gyro_radps)) << "gyro of sample " << i;
      }
      if (want.has_accel()) {
        EXPECT_TRUE(near(got.accel_mps2, want.accel_mps2, e.tolerance.accel_mps2)) << "accel of sample " << i;
      }
      if (want.has_mag()) {
        EXPECT_TRUE(near(got.mag_uT, want.mag_uT, e.tolerance.mag_uT)) << "mag of sample " << i;
      }
    }
    EXPECT_EQ(d.counters.samples, e.expected.size());
    EXPECT_EQ(d.counters.discarded_bytes, 0u);
    EXPECT_EQ(d.counters.checksum_errors, 0u);
    EXPECT_EQ(d.counters.malformed, 0u);
    EXPECT_EQ(d.counters.oversize, 0u);
  }
  if (!stream) return;
  for (const ex::ExampleStream& e : ex::example_streams(protocol, 3)) {  // small: every split
    SCOPED_TRACE(e.label);
    p::test::expect_split_invariant([&] { return p::make_decoder(protocol, e.options); }, e.bytes, 20);
  }
}

INSTANTIATE_TEST_SUITE_P(table, example_streams, ::testing::ValuesIn(table_rows()),
                         [](const ::testing::TestParamInfo<std::string>& row) { return row.param; });

}  // namespace
