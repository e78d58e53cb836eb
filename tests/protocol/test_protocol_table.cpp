// The protocol descriptor table: names, factories, content sniffing for `--protocol auto`,
// layout lookup, and the counters' JSON shape.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "decoder_test_util.hpp"
#include "imucal/core/error.hpp"
#include "protocol/byte_order.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/candump_record.hpp"
#include "protocol/layout_lookup.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/function_sink.hpp"
#include "protocol/protocol_descriptor.hpp"
#include "protocol/witmotion_encoder.hpp"

namespace imucal::protocol {
namespace {

using namespace test;

ImuSample sample(int i) {
  ImuSample s;
  s.time_ns = 1'000'000LL * (i + 1);
  s.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
  s.gyro_radps = {0.1, 0.2, 0.3};
  s.accel_mps2 = {0, 0, 9.8};
  s.mag_uT = {20, 0, 40};
  return s;
}

Bytes witmotion_head() {
  Bytes b;
  WitmotionEncoder enc;
  for (int i = 0; i < 30; ++i) enc.encode(sample(i), b);
  return b;
}
Bytes mavlink_head() {
  Bytes b;
  MavlinkEncoder enc;
  for (int i = 0; i < 30; ++i) {
    enc.encode_scaled_imu(sample(i), b);
    enc.encode_heartbeat(b);
  }
  return b;
}
Bytes tlog_head() {
  Bytes b;
  MavlinkEncoder enc;
  for (int i = 0; i < 30; ++i) {
    std::uint8_t ts[8];
    bytes::store_u64_be(ts, 1'700'000'000'000'000ULL + static_cast<std::uint64_t>(i) * 5000);
    b.insert(b.end(), ts, ts + 8);
    enc.encode_highres_imu(sample(i), b);
  }
  return b;
}
Bytes csv_head() {
  const std::string s = "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps\n0.1,1,2,3\n0.2,1,2,3\n";
  return Bytes(s.begin(), s.end());
}
Bytes candump_head() {
  CanEncoder enc(CanLayout::load("bosch-mm7"));
  std::string s;
  for (int i = 0; i < 5; ++i) {
    std::vector<CanFdFrame> frames;
    enc.encode(sample(i), static_cast<std::uint32_t>(i), frames);
    for (const auto& f : frames) {
      CandumpRecord r;
      r.time_ns = 1'700'000'000'000'000'000LL + i * 1'000'000;
      std::strcpy(r.interface, "can0");
      r.frame = f;
      s += format_candump_line(r) + "\n";
    }
  }
  return Bytes(s.begin(), s.end());
}

TEST(proto_table, names_and_factories) {
  std::vector<std::string> names;
  for (const auto& p : protocol_table()) names.emplace_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"mavlink", "tlog", "ulog", "mcap", "rosbag", "dataflash",
                                             "dataflash_text", "witmotion", "witmotion_record", "csv",
                                             "candump", "hid", "can"}));
  for (const char* name : {"mavlink", "tlog", "witmotion", "csv"}) {
    auto d = make_decoder(name, nlohmann::json::object());
    ASSERT_NE(d, nullptr) << name;
    EXPECT_EQ(d->framing(), Framing::kStream) << name;
    EXPECT_FALSE(find_protocol(name)->needs_layout);
  }
  EXPECT_EQ(make_decoder("hid", {{"layout", "dualsense"}})->framing(), Framing::kDatagram);
  EXPECT_EQ(make_decoder("can", {{"layout", "bosch-mm7"}})->framing(), Framing::kDatagram);
  EXPECT_EQ(make_decoder("candump", {{"layout", "bosch-mm7"}, {"interface", "can0"}})->framing(), Framing::kStream);
  EXPECT_EQ(make_decoder("mavlink", nullptr)->framing(), Framing::kStream);  // null = defaults
  try {
    make_decoder("nmea", {});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mavlink, tlog"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_decoder("hid", {{"layout", "no-such-pad"}}), ConfigError);
  EXPECT_THROW(make_decoder("witmotion", {{"gyro_range", 2000}}), ConfigError);
  EXPECT_THROW(make_decoder("witmotion", nlohmann::json::array()), ConfigError);
}

// The contract every row of the table keeps, checked for each row as it stands (a new row is
// checked without an edit here): an unknown option key is refused naming it; a layout
// protocol without its layout is refused naming "layout"; the decoder's framing is the row's;
// every byte fed is counted; no input gives no sample; noise scores no probe of 80 or more.
TEST(proto_table, every_row_keeps_the_decoder_contract) {
  std::mt19937 rng(11);
  const Bytes noise = random_bytes(rng, 4096);
  for (const ProtocolDescriptor& row : protocol_table()) {
    const std::string name(row.name);
    nlohmann::json options = nlohmann::json::object();
    if (row.needs_layout) {
      EXPECT_THAT([&] { make_decoder(name, options); },
                  ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("layout")))
          << name;
      options["layout"] = name == "hid" ? "dualsense" : "bosch-mm7";
      if (name == "candump") options["interface"] = "can0";
    }
    nlohmann::json unknown = options;
    unknown["no_such_option"] = 1;
    EXPECT_THAT([&] { make_decoder(name, unknown); },
                ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("no_such_option")))
        << name;
    const auto decoder = make_decoder(name, options);
    ASSERT_NE(decoder, nullptr) << name;
    EXPECT_EQ(decoder->framing(), row.framing) << name;
    std::size_t samples = 0;
    imucal::protocol::FunctionSink count([&](const imucal::ImuSample&) { ++samples; });
    decoder->finish(count);
    EXPECT_EQ(samples, 0u) << name;
    if (row.framing == Framing::kStream) {
      decoder->feed(noise, 0, count);
      decoder->finish(count);
      EXPECT_EQ(decoder->counters().bytes, noise.size()) << name;
      EXPECT_LT(row.probe(noise), 80) << name;
    } else {
      EXPECT_EQ(row.probe(noise), 0) << name;  // the transport says what a datagram is
    }
  }
}

TEST(proto_table, probe_recognises_each_stream_format) {
  const std::pair<const char*, Bytes> cases[] = {{"witmotion", witmotion_head()},
                                                 {"mavlink", mavlink_head()},
                                                 {"tlog", tlog_head()},
                                                 {"csv", csv_head()},
                                                 {"candump", candump_head()}};
  for (const auto& [name, head] : cases) {
    int score = 0;
    const ProtocolDescriptor* p = probe_protocol(head, &score);
    ASSERT_NE(p, nullptr) << name;
    EXPECT_EQ(p->name, name) << "score " << score;
    EXPECT_GE(score, 80) << name;
  }
  std::mt19937 rng(4);
  const Bytes noise = random_bytes(rng, 4096);
  EXPECT_EQ(probe_protocol(noise), nullptr);
  EXPECT_EQ(probe_protocol(Bytes{}), nullptr);
}

TEST(proto_layout_lookup, path_environment_and_source_tree) {
  const auto p = find_layout_file("hid", "dualsense");
  EXPECT_TRUE(std::filesystem::exists(p)) << p;
  EXPECT_EQ(find_layout_file("hid", p.string()), p);
  const std::filesystem::path dir = std::filesystem::path(IMUCAL_BINARY_DIR) / "layouts_env";
  std::filesystem::create_directories(dir / "can");
  std::ofstream(dir / "can" / "mine.json") << "{}";
  ::setenv("IMUCAL_PROTOCOLS_DIR", dir.c_str(), 1);
  EXPECT_EQ(find_layout_file("can", "mine"), dir / "can" / "mine.json");
  // The layout exists but is not a valid one: the message names the file.
  try {
    CanLayout::load("mine");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mine.json"), std::string::npos) << e.what();
  }
  ::unsetenv("IMUCAL_PROTOCOLS_DIR");
  try {
    find_layout_file("can", "mine");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tried"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "broken.json") << "{\"name\": ";
  EXPECT_THROW(read_json_file(dir / "broken.json"), ConfigError);
}

TEST(proto_decoder_counters, json_shape) {
  DecoderCounters c;
  c.frames = 3;
  c.checksum_errors = 1;
  const nlohmann::json j = to_json(c);
  EXPECT_EQ(j["frames"], 3);
  EXPECT_EQ(j["checksum_errors"], 1);
  EXPECT_EQ(j.size(), 11u);
}

// The two log formats announce themselves at their first byte; nothing else claims them.
TEST(proto_table, flight_logs_are_recognised_by_their_magic) {
  const Bytes ulog = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35, 0x01, 0, 0, 0, 0, 0, 0, 0, 0};
  int score = 0;
  const ProtocolDescriptor* p = probe_protocol(ulog, &score);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->name, "ulog");
  EXPECT_EQ(score, 100);
  Bytes fmt = {0xA3, 0x95, 0x80, 0x80, 89, 'F', 'M', 'T', 0};
  fmt.resize(89, 0);
  p = probe_protocol(fmt, &score);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->name, "dataflash");
  const Bytes near_miss = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x36, 0x01};
  EXPECT_EQ(find_protocol("ulog")->probe(near_miss), 0);
  EXPECT_EQ(find_protocol("dataflash")->probe(Bytes{0xA3, 0x95, 0x80, 0x81, 89}), 0);
  // DataFlash's text form, by its first FMT line; a sample CSV is not one.
  const std::string text = "FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\r\n";
  p = probe_protocol(Bytes(text.begin(), text.end()), &score);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->name, "dataflash_text");
  EXPECT_EQ(score, 100);
  const std::string csv = "time_ns,gyro_x_radps,gyro_y_radps,gyro_z_radps\n1,0,0,0\n";
  EXPECT_EQ(find_protocol("dataflash_text")->probe(Bytes(csv.begin(), csv.end())), 0);
}

// Every decoder states the axes its samples come in.
TEST(proto_table, every_protocol_states_its_axes) {
  for (const auto& p : protocol_table()) {
    EXPECT_FALSE(p.axes.empty()) << p.name;
  }
  for (const char* name : {"mavlink", "tlog", "ulog", "dataflash", "dataflash_text"}) {
    EXPECT_EQ(find_protocol(name)->axes, "FRD") << name;
  }
  EXPECT_EQ(find_protocol("witmotion")->axes, "sensor");
}

}  // namespace
}  // namespace imucal::protocol
