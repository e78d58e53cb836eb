// CSV lines over a serial port: header from the stream or configured, contract (docs/contracts.md §2) and x-io Fusion
// names, arrival time without a time column, bad rows, over-long lines, board restarts, and a
// round trip through our own sample CSV writer.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "decoder_test_util.hpp"
#include "imucal/core/error.hpp"
#include "io/sample_csv_writer.hpp"
#include "protocol/csv_line_decoder.hpp"
#include "core/units.hpp"

namespace imucal::protocol {
namespace {

using namespace test;

MakeDecoder make(CsvLineOptions o = {}) {
  return [o] { return std::make_unique<CsvLineDecoder>(o); };
}

Bytes text(std::string_view s) { return Bytes(s.begin(), s.end()); }

TEST(proto_csv_lines, header_from_the_stream) {
  const Bytes in = text(
      "time_s,gyr_x_dps,gyr_y_dps,gyr_z_dps,acc_x_g,acc_y_g,acc_z_g\r\n"
      "0.010,1,2,3,0,0,1\r\n"
      "0.020,4,5,6,0,0,1\r\n");
  const Decoded d = decode_whole(make(), in);
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.samples[0].time_ns, 10'000'000);
  EXPECT_EQ(d.samples[0].present, ImuSample::kGyro | ImuSample::kAccel);
  EXPECT_DOUBLE_EQ(d.samples[1].gyro_radps[2], units::deg_to_rad(6));
  EXPECT_DOUBLE_EQ(d.samples[1].accel_mps2[2], units::kStandardGravity_mps2);
  EXPECT_EQ(d.counters.frames, 3u);
  EXPECT_EQ(d.counters.malformed, 0u);
  expect_split_invariant(make(), in);
}

TEST(proto_csv_lines, fusion_style_header) {
  const Bytes in = text(
      "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),"
      "Accelerometer Y (g),Accelerometer Z (g),Magnetometer X (uT),Magnetometer Y (uT),Magnetometer Z (uT)\n"
      "0,0.01644619,-0.1517251,0.1080897,0.001015204,-0.02045836,0.9970807,15.3017,0.4328527,-41.06483\n");
  const Decoded d = decode_whole(make(), in);
  ASSERT_EQ(d.samples.size(), 1u);
  EXPECT_EQ(d.samples[0].present, ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag);
  EXPECT_DOUBLE_EQ(d.samples[0].mag_uT[2], -41.06483);
}

TEST(proto_csv_lines, configured_header_without_time_uses_arrival) {
  const CsvLineOptions o = CsvLineOptions::from_json({{"header", "gyr_x_radps,gyr_y_radps,gyr_z_radps"}});
  auto dec = make(o)();
  std::vector<ImuSample> out;
  FunctionSink sink([&](const ImuSample& s) { out.push_back(s); });
  const Bytes a = text("0.1,0.2,0.3\n");
  const Bytes b = text("0.4,0.5,0.6\n");
  dec->feed(a, 1000, sink);
  dec->feed(b, 2000, sink);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].time_ns, 1000);
  EXPECT_EQ(out[1].time_ns, 2000);
  EXPECT_DOUBLE_EQ(out[1].gyro_radps[0], 0.4);
  EXPECT_EQ(out[1].present, ImuSample::kGyro);
  EXPECT_THROW(CsvLineOptions::from_json({{"header", "a,b,c"}}), ConfigError);
  EXPECT_THROW(CsvLineOptions::from_json({{"headers", "time_s,gyr_x_radps"}}), ConfigError);
}

TEST(proto_csv_lines, bad_rows_overlong_lines_and_a_restarted_board) {
  std::string s = "boot message from the board\n";          // before the header: malformed
  s += "time_ns,gyr_x_radps,gyr_y_radps,gyr_z_radps\n";
  s += "1000,0.1,0.2,0.3\n";
  s += "2000,0.1,zz,0.3\n";                                  // malformed
  s += "3000," + std::string(2000, '9') + "\n";               // oversize
  s += "4000,0.1,0.2\n";                                     // too few cells: malformed
  s += "time_ns,acc_x_mps2,acc_y_mps2,acc_z_mps2\n";         // board restarted, new header
  s += "5000,1,2,3\n";
  const Bytes in = text(s);
  const Decoded d = decode_whole(make(), in);
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.samples[0].time_ns, 1000);
  EXPECT_EQ(d.samples[1].time_ns, 5000);
  EXPECT_EQ(d.samples[1].present, ImuSample::kAccel);
  EXPECT_EQ(d.counters.malformed, 3u);
  EXPECT_EQ(d.counters.oversize, 1u);
  EXPECT_EQ(d.counters.resyncs, 1u);
  EXPECT_EQ(d.counters.unknown_messages, 1u);  // the second header
  expect_split_invariant(make(), in, 20);
}

TEST(proto_csv_lines, round_trip_through_our_sample_csv_writer) {
  char* buf = nullptr;
  std::size_t size = 0;
  std::FILE* mem = open_memstream(&buf, &size);
  ASSERT_NE(mem, nullptr);
  std::vector<ImuSample> written;
  {
    io::SampleCsvWriter w(mem, "memory");
    std::mt19937 rng(8);
    std::normal_distribution<double> n(0, 2);
    for (int i = 0; i < 300; ++i) {
      ImuSample s;
      s.time_ns = 1'000'000'000LL + i * 5'000'000LL;
      s.present = static_cast<std::uint8_t>(1 + i % 7);
      s.gyro_radps = {n(rng), n(rng), n(rng)};
      s.accel_mps2 = {n(rng), n(rng), n(rng)};
      s.mag_uT = {n(rng), n(rng), n(rng)};
      if (!s.has_gyro()) s.gyro_radps = {};
      if (!s.has_accel()) s.accel_mps2 = {};
      if (!s.has_mag()) s.mag_uT = {};
      w.write(s);
      written.push_back(s);
    }
    w.finish();
  }
  std::fclose(mem);
  const std::string csv(buf, size);
  std::free(buf);
  // Line noise between rows, as a flaky serial link produces.
  std::string noisy;
  std::size_t line = 0, begin = 0;
  for (std::size_t i = 0; i < csv.size(); ++i) {
    if (csv[i] != '\n') continue;
    noisy += csv.substr(begin, i + 1 - begin);
    if (++line % 17 == 0) noisy += "\x07\x13#noise\n";
    begin = i + 1;
  }
  const Bytes in = text(noisy);
  const Decoded d = decode_whole(make(), in);
  ASSERT_EQ(d.samples.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) {
    EXPECT_TRUE(same_sample(d.samples[i], written[i])) << i;
  }
  EXPECT_EQ(d.counters.malformed, line / 17);
  expect_split_invariant(make(), std::span(in).first(700), 20);
}

}  // namespace
}  // namespace imucal::protocol
