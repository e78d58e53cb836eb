// ArduPilot DataFlash logs in their text form (.log): the real binary log converted to text by
// the independent reader (tests/reference/dataflash_reference.py --to-text) must decode to the
// binary decoder's samples; hand-written logs for units, damage and line endings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "decoder_test_util.hpp"
#include "protocol/dataflash_decoder.hpp"
#include "protocol/dataflash_text_decoder.hpp"
#include "support/temp_dir.hpp"

namespace {

using imucal::ImuSample;
using imucal::protocol::DataflashDecoder;
using imucal::protocol::DataflashOptions;
using imucal::protocol::DataflashTextDecoder;
using namespace imucal::protocol::test;

const std::string kTextLogs = IMUCAL_SOURCE_DIR "/../shared/data/logs/";

MakeDecoder make_text(DataflashOptions options = {}) {
  return [options] { return std::make_unique<DataflashTextDecoder>(options); };
}

Bytes bytes_of(const std::string& text) { return Bytes(text.begin(), text.end()); }

// A log as Mission Planner writes one, after ArduPilot 4.x: the description, then records.
// Unit ids are printed as their character codes: s 115, # 35, E 69, k 107, o 111, G 71, O 79,
// - 45; multiplier ids F 70, 0 48, C 67, B 66.
std::string described_text(const std::string& gyro_unit = "E", const std::string& t_mult = "-") {
  std::string s =
      "FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\n"
      "FMT, 177, 76, UNIT, QbZ, TimeUS,Id,Label\n"
      "FMT, 178, 20, MULT, Qbd, TimeUS,Id,Mult\n"
      "FMT, 179, 44, FMTU, QBNN, TimeUS,FmtType,UnitIds,MultIds\n"
      "FMT, 162, 40, IMU, QBffffffcB, TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,T,GH\n"
      "FMT, 117, 19, MAG, QBhhhB, TimeUS,I,MagX,MagY,MagZ,Health\n"
      "FMT, 91, 75, MSG, QZ, TimeUS,Message\n";
  for (const char* unit : {"115, s", "35, instance", "69, rad/s", "107, deg/s", "111, m/s/s",
                           "71, Gauss", "79, degC", "45, "}) {
    s += std::string("UNIT, 0, ") + unit + "\n";
  }
  s += "MULT, 0, 70, 1e-06\nMULT, 0, 48, 1.0\nMULT, 0, 67, 0.001\nMULT, 0, 66, 0.01\n";
  s += "FMTU, 0, 162, s#" + gyro_unit + gyro_unit + gyro_unit + "oooO-, F-000000" + t_mult + "-\n";
  s += "FMTU, 0, 117, s#GGG-, F-CCC-\n";
  s += "MSG, 5, ArduSub V4.1.0, a message, with commas\n";
  return s;
}

std::string imu_line(std::uint64_t t_us, int instance, int k) {
  char line[256];
  const float g = 0.1f * static_cast<float>(k);
  std::snprintf(line, sizeof line, "IMU, %llu, %d, %.9g, %.9g, %.9g, 0.5, -0.25, -9.75, 45.12, 1\n",
                static_cast<unsigned long long>(t_us), instance, static_cast<double>(instance ? -g : g),
                static_cast<double>(2 * g), static_cast<double>(3 * g));
  return line;
}

std::string text_log(const std::string& gyro_unit = "E", const std::string& t_mult = "-") {
  std::string s = described_text(gyro_unit, t_mult);
  for (int k = 0; k < 10; ++k) {
    const std::uint64_t t = 1'000'000 + 2500u * static_cast<unsigned>(k);
    s += imu_line(t, 0, k) + imu_line(t, 1, k);
    if (k % 4 == 0) s += "MAG, " + std::to_string(t + 100) + ", 0, 210, -35, 420, 1\n";
  }
  return s;
}

TEST(proto_dataflash_text, scales_through_fmtu_unit_and_mult) {
  const Bytes log = bytes_of(text_log());
  const Decoded d = decode_whole(make_text(), log);
  const std::vector<ImuSample>& s = d.samples;
  ASSERT_EQ(s.size(), 13u);
  EXPECT_EQ(s[0].time_ns, 1'000'000'000);
  EXPECT_EQ(s[0].present, ImuSample::kGyro | ImuSample::kAccel | ImuSample::kTemperature);
  EXPECT_EQ(s[0].temperature_degC, 45.12);  // format c: printed scaled, not scaled again
  EXPECT_EQ(s[0].accel_mps2[2], -9.75);
  const ImuSample& mag = s[1];
  ASSERT_EQ(mag.present, ImuSample::kMag);
  EXPECT_EQ(mag.time_ns, 1'000'100'000);
  EXPECT_NEAR(mag.mag_uT[0], 21.0, 1e-12);  // 210 mGauss: multiplier C, unit Gauss
  EXPECT_NEAR(mag.mag_uT[2], 42.0, 1e-12);
  // A float column is the float32 the vehicle logged, whatever digits print it.
  const float g9 = 0.1f * 9.0f;
  EXPECT_EQ(s.back().gyro_radps[2], static_cast<double>(3 * g9));
  EXPECT_EQ(d.counters.filtered, 10u);  // instance 1
  EXPECT_EQ(d.counters.malformed, 0u);  // the MSG with commas in its text included
  EXPECT_EQ(d.counters.unknown_messages, 0u);
  EXPECT_EQ(d.counters.frames, static_cast<std::uint64_t>(std::count(log.begin(), log.end(), '\n')));
  expect_split_invariant(make_text(), log, 50);
}

// As in the binary form, the FMTU multiplier of a c, C, e, E or L column does not apply: the
// format character carries the scale, and the text prints the scaled value.
TEST(proto_dataflash_text, a_multiplier_on_a_scaled_column_is_not_applied_twice) {
  const Decoded d = decode_whole(make_text(), bytes_of(text_log("E", "B")));
  ASSERT_FALSE(d.samples.empty());
  EXPECT_EQ(d.samples[0].temperature_degC, 45.12);
}

TEST(proto_dataflash_text, deg_per_s_is_converted_and_an_unknown_unit_is_not_guessed) {
  const Decoded d = decode_whole(make_text(), bytes_of(text_log("k")));
  ASSERT_FALSE(d.samples.empty());
  EXPECT_NEAR(d.samples.back().gyro_radps[0], 0.9 * M_PI / 180.0, 1e-7);
  const Decoded o = decode_whole(make_text(), bytes_of(text_log("s")));  // gyro "in seconds"
  for (const ImuSample& s : o.samples) EXPECT_FALSE(s.has_gyro());
  EXPECT_EQ(o.counters.malformed, 10u);
}

// CRLF, tabs, missing or extra blanks around the commas, blank lines: the same log.
TEST(proto_dataflash_text, line_endings_and_blanks_do_not_matter) {
  const std::string plain = text_log();
  std::string crlf;
  for (const char c : plain) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  std::string tight;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    if (plain[i] == ' ' && i > 0 && plain[i - 1] == ',') continue;
    tight += plain[i];
  }
  std::string loose = "\n  \r\n";
  for (const char c : plain) loose += c == ',' ? std::string(" \t,  ") : c == '\n' ? std::string("\t\n\n") : std::string(1, c);
  const Decoded expected = decode_whole(make_text(), bytes_of(plain));
  for (const std::string* variant : {&crlf, &tight, &loose}) {
    const Decoded d = decode_whole(make_text(), bytes_of(*variant));
    ASSERT_EQ(d.samples.size(), expected.samples.size()) << *variant;
    for (std::size_t i = 0; i < d.samples.size(); ++i) {
      ASSERT_TRUE(same_sample(d.samples[i], expected.samples[i])) << i << "\n" << *variant;
    }
    EXPECT_EQ(d.counters.malformed, 0u);
    EXPECT_EQ(d.counters.unknown_messages, 0u);
  }
  expect_split_invariant(make_text(), bytes_of(crlf), 50);
}

// Each damaged line is counted once and costs nothing but itself.
TEST(proto_dataflash_text, damage_is_counted_and_loses_nothing_else) {
  const std::string clean = text_log();
  const std::string description = described_text();
  std::string damaged = description;
  damaged += "~garbage \x01\x02\xff, 1, 2\n";                        // unknown (no FMT)
  damaged += "XKF9, 1000, 1, 2, 3\n";                                 // unknown (no FMT)
  damaged += "IMU, " + std::string(DataflashTextDecoder::kMaxLineBytes, '7') + "\n";  // oversize
  damaged += "IMU, 1000, 0, 0.1, 0.2\n";                              // malformed: 5 of 10 fields
  damaged += "IMU, 1000, 0, 0.1, 0.2, 0.3, 0.5, -0.25, -9.75, 45.12, 1, 7\n";  // malformed: 11
  damaged += "IMU, 1000, 0, 0.1, zero, 0.3, 0.5, -0.25, -9.75, 45.12, 1\n";   // malformed: number
  damaged += "IMU, -1000, 0, 0.1, 0.2, 0.3, 0.5, -0.25, -9.75, 45.12, 1\n";   // malformed: TimeUS
  damaged += "FMT, 300, 3, BAD, B, X\n";                              // malformed: type > 255
  damaged += "FMT, 90, 3, BAD, Bx, X,Y\n";                            // malformed: format x
  damaged += clean.substr(description.size());
  damaged += "IMU, 1";  // cut off at the end: a line without its newline, malformed
  const Decoded c = decode_whole(make_text(), bytes_of(clean));
  const Decoded d = decode_whole(make_text(), bytes_of(damaged));
  ASSERT_EQ(d.samples.size(), c.samples.size());
  for (std::size_t i = 0; i < d.samples.size(); ++i) ASSERT_TRUE(same_sample(d.samples[i], c.samples[i])) << i;
  EXPECT_EQ(d.counters.unknown_messages, 2u);
  EXPECT_EQ(d.counters.oversize, 1u);
  EXPECT_EQ(d.counters.malformed, 7u);
  EXPECT_EQ(d.counters.resyncs, 1u);
  EXPECT_EQ(d.counters.discarded_bytes, DataflashTextDecoder::kMaxLineBytes + 6);
  expect_split_invariant(make_text(), bytes_of(damaged), 20);
}

// A sensor whose value is not finite is left out, values and all; the others of the record stay.
TEST(proto_dataflash_text, a_value_that_is_not_finite_drops_its_sensor_only) {
  std::string log = described_text();
  log += "IMU, 1000, 0, 0.1, 0.2, 1e999, 0.5, -0.25, -9.75, 45.12, 1\n";
  log += "IMU, 2000, 0, 0.1, 0.2, 0.3, 0.5, nan, -9.75, 45.12, 1\n";
  const Decoded d = decode_whole(make_text(), bytes_of(log));
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.samples[0].present, ImuSample::kAccel | ImuSample::kTemperature);
  EXPECT_EQ(d.samples[0].gyro_radps, (imucal::Vec3d{0.0, 0.0, 0.0}));
  EXPECT_EQ(d.samples[1].present, ImuSample::kGyro | ImuSample::kTemperature);
  EXPECT_EQ(d.samples[1].accel_mps2, (imucal::Vec3d{0.0, 0.0, 0.0}));
  EXPECT_EQ(d.counters.malformed, 2u);
}

TEST(proto_dataflash_text, selects_the_instance_and_lists_the_sources) {
  DataflashOptions o;
  o.instance = 1;
  const Decoded d = decode_whole(make_text(o), bytes_of(text_log()));
  const auto gyro = std::count_if(d.samples.begin(), d.samples.end(),
                                  [](const ImuSample& s) { return s.has_gyro(); });
  EXPECT_EQ(gyro, 10);
  EXPECT_EQ(d.samples.back().gyro_radps[0], static_cast<double>(-0.1f * 9.0f));

  DataflashTextDecoder decoder(o);
  imucal::protocol::FunctionSink sink([](const ImuSample&) {});
  const Bytes log = bytes_of(text_log());
  decoder.feed(log, 0, sink);
  decoder.finish(sink);
  const nlohmann::json sources = decoder.describe_sources();
  ASSERT_EQ(sources.size(), 3u) << sources.dump();
  EXPECT_EQ(sources[0]["message"], "IMU");
  EXPECT_EQ(sources[0]["used"], false);
  EXPECT_EQ(sources[1]["instance"], 1);
  EXPECT_EQ(sources[1]["used"], true);
  EXPECT_EQ(sources[1]["records"], 10);
  EXPECT_EQ(sources[2]["message"], "MAG");
}

TEST(proto_dataflash_text, batch_sampler_records_as_mission_planner_prints_them) {
  // ISBD's int16[32] columns print as "[v0 v1 ... v31]"
  std::string log = text_log();
  log += "FMT, 190, 31, ISBH, QHBBHHQf, TimeUS,N,type,instance,mul,smp_cnt,SampleUS,smp_rate\n";
  log += "FMT, 191, 207, ISBD, QHHaaa, TimeUS,N,seqno,x,y,z\n";
  log += "ISBH, 2500000, 7, 1, 0, 938, 32, 2000000, 1000\n";
  std::string axes[3];
  for (int a = 0; a < 3; ++a) {
    axes[a] = "[";
    for (int k = 0; k < 32; ++k) axes[a] += (k ? " " : "") + std::to_string((a + 1) * (k - 40));
    axes[a] += "]";
  }
  log += "ISBD, 2600000, 7, 0, " + axes[0] + ", " + axes[1] + ", " + axes[2] + "\n";
  log += "ISBD, 2600000, 7, 1, [1 2 3], " + axes[1] + ", " + axes[2] + "\n";  // 3 values, not 32
  DataflashOptions o;
  o.batch_sampler = true;
  const Decoded d = decode_whole(make_text(o), bytes_of(log));
  std::vector<ImuSample> gyro;
  for (const ImuSample& s : d.samples)
    if (s.has_gyro()) gyro.push_back(s);
  ASSERT_EQ(gyro.size(), 32u);
  EXPECT_EQ(gyro[31].time_ns, 2'031'000'000);
  EXPECT_DOUBLE_EQ(gyro[31].gyro_radps[2], 3.0 * (31 - 40) / 938.0);
  EXPECT_EQ(d.counters.malformed, 1u);
}

TEST(proto_dataflash_text, recognises_a_text_log_by_its_first_fmt_line) {
  const auto looks = [](const std::string& s) { return DataflashTextDecoder::looks_like_log(bytes_of(s)); };
  EXPECT_TRUE(looks("FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\n"));
  EXPECT_TRUE(looks("\r\n\n  FMT,128,89,FMT,BBnNZ,Type,Length,Name,Format,Columns\r\nIMU, 1"));
  EXPECT_TRUE(looks("\xEF\xBB\xBF" "FMT, 162, 40, IMU, QBffffffcB, TimeUS,I"));
  EXPECT_FALSE(looks("IMU, 1, 2\nFMT, 128, 89, FMT, BBnNZ, Type\n"));  // not the first line
  EXPECT_FALSE(looks("FMT, 128, 89, FMT, BBnXZ, Type\n"));             // X: no format char
  EXPECT_FALSE(looks("FMTU, 128, 89, FMT, BBnNZ, Type\n"));
  EXPECT_FALSE(looks("time_ns,gyro_x_radps,gyro_y_radps\n"));
  EXPECT_FALSE(looks(""));
  EXPECT_FALSE(DataflashTextDecoder::looks_like_log(Bytes{0xA3, 0x95, 0x80, 0x80, 89, 'F', 'M', 'T'}));
}

// ---- the real log, converted to text by the independent reader ----------------------------

// Writes `bin` as text with tests/reference/dataflash_reference.py; false if that fails.
bool reference_to_text(const std::string& bin, const std::string& out) {
  const std::string cmd = "/usr/bin/python3 '" IMUCAL_SOURCE_DIR "/tests/reference/dataflash_reference.py' '" +
                          bin + "' --to-text '" + out + "' 2>/dev/null";
  return std::system(cmd.c_str()) == 0;
}

double max_difference(const imucal::Vec3d& a, const imucal::Vec3d& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < 3; ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// The reader prints f columns with %.9g (which names the float32 exactly) and d, c, C, e, E, L
// with repr() (which names the double exactly); TimeUS and the integer columns are exact. So the
// text decodes to the binary's samples bit for bit: the tolerance is zero.
TEST(proto_dataflash_text, the_real_log_as_text_decodes_to_the_binary_decoders_samples) {
  const std::string bin = kTextLogs + "ardusub_small.BIN";
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << bin << " not present";
  const imucal::test_support::TempDir dir;
  const std::string log = dir.file("ardusub_small.log");
  ASSERT_TRUE(reference_to_text(bin, log)) << "tests/reference/dataflash_reference.py --to-text failed";
  const Bytes text = read_bytes(log);
  const Decoded b = decode_whole([] { return std::make_unique<DataflashDecoder>(); }, read_bytes(bin));
  const Decoded t = decode_whole(make_text(), text);
  EXPECT_EQ(t.counters.malformed, 0u);
  EXPECT_EQ(t.counters.unknown_messages, 0u);
  EXPECT_EQ(t.counters.oversize, 0u);
  EXPECT_EQ(t.counters.discarded_bytes, 0u);
  EXPECT_EQ(t.counters.samples, b.counters.samples);
  EXPECT_EQ(t.counters.filtered, b.counters.filtered);
  EXPECT_EQ(t.counters.frames, b.counters.frames);  // one line per message
  ASSERT_EQ(t.samples.size(), b.samples.size());
  ASSERT_EQ(b.samples.size(), 594u + 237u);  // IMU 0 at 25 Hz, MAG 0 at 10 Hz
  double gyro = 0, accel = 0, mag = 0, temperature = 0;
  for (std::size_t i = 0; i < b.samples.size(); ++i) {
    const ImuSample& x = b.samples[i];
    const ImuSample& y = t.samples[i];
    ASSERT_EQ(x.time_ns, y.time_ns) << i;
    ASSERT_EQ(x.present, y.present) << i;
    gyro = std::max(gyro, max_difference(x.gyro_radps, y.gyro_radps));
    accel = std::max(accel, max_difference(x.accel_mps2, y.accel_mps2));
    mag = std::max(mag, max_difference(x.mag_uT, y.mag_uT));
    if (x.has_temperature()) temperature = std::max(temperature, std::abs(x.temperature_degC - y.temperature_degC));
  }
  std::printf("[ text log ] %zu samples; largest differences .bin - .log: gyro %g rad/s, accel %g m/s^2, "
              "mag %g uT, temperature %g degC\n",
              b.samples.size(), gyro, accel, mag, temperature);
  EXPECT_EQ(gyro, 0.0);
  EXPECT_EQ(accel, 0.0);
  EXPECT_EQ(mag, 0.0);
  EXPECT_EQ(temperature, 0.0);

  DataflashDecoder binary;
  DataflashTextDecoder textual;
  imucal::protocol::FunctionSink sink([](const ImuSample&) {});
  binary.feed(read_bytes(bin), 0, sink);
  binary.finish(sink);
  textual.feed(text, 0, sink);
  textual.finish(sink);
  EXPECT_EQ(textual.describe_sources(), binary.describe_sources());

  expect_same(t, decode_bytewise(make_text(), text), "byte by byte");
}

}  // namespace
