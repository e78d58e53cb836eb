// CAN signal layouts: bit fields (DBC conventions), the shipped Bosch MM7.10 layout, the
// rolling-counter rule, SocketCAN records and the encoder round trip.
#include <gtest/gtest.h>

#include <cstring>

#include <nlohmann/json.hpp>

#include "decoder_test_util.hpp"
#include "imucal/core/error.hpp"
#include "protocol/can_bits.hpp"
#include "protocol/can_decoder.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/protocol_descriptor.hpp"
#include "core/units.hpp"

#if __has_include(<linux/can.h>)
#include <linux/can.h>
static_assert(sizeof(struct can_frame) == imucal::protocol::kCanMtu);
static_assert(sizeof(struct canfd_frame) == imucal::protocol::kCanFdMtu);
static_assert(offsetof(struct can_frame, data) == offsetof(imucal::protocol::CanFrame, data));
static_assert(offsetof(struct can_frame, len8_dlc) == offsetof(imucal::protocol::CanFrame, len8_dlc));
static_assert(offsetof(struct canfd_frame, flags) == offsetof(imucal::protocol::CanFdFrame, flags));
static_assert(CAN_EFF_FLAG == imucal::protocol::kCanEffFlag && CAN_ERR_FLAG == imucal::protocol::kCanErrFlag);
#endif

namespace imucal::protocol {
namespace {

using namespace test;

CanFdFrame frame(std::uint32_t id, const Bytes& data) {
  CanFdFrame f;
  f.can_id = id;
  f.len = static_cast<std::uint8_t>(data.size());
  if (!data.empty()) std::memcpy(f.data, data.data(), data.size());
  return f;
}

struct Collect {
  std::vector<ImuSample> samples;
  FunctionSink<std::function<void(const ImuSample&)>> sink{[this](const ImuSample& s) { samples.push_back(s); }};
};

TEST(proto_can_bits, little_and_big_endian_as_in_dbc) {
  const std::uint8_t data[8] = {0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE, 0xF0};
  // 0|16@1+ : bytes 0..1 little endian.
  EXPECT_EQ(extract_bits(data, {0, 16, ByteOrder::kLittleEndian}), 0x3412u);
  // 4|8@1+ : high nibble of byte 0, low nibble of byte 1.
  EXPECT_EQ(extract_bits(data, {4, 8, ByteOrder::kLittleEndian}), 0x41u);
  // 7|16@0+ : Motorola, MSB at bit 7 of byte 0 -> bytes 0..1 big endian.
  EXPECT_EQ(extract_bits(data, {7, 16, ByteOrder::kBigEndian}), 0x1234u);
  // 3|8@0+ : low nibble of byte 0 then high nibble of byte 1.
  EXPECT_EQ(extract_bits(data, {3, 8, ByteOrder::kBigEndian}), 0x23u);
  EXPECT_EQ(bytes_needed({7, 16, ByteOrder::kBigEndian}), 2u);
  EXPECT_EQ(bytes_needed({48, 4, ByteOrder::kLittleEndian}), 7u);
  EXPECT_EQ(sign_extend(0xFFFF, 16), -1);
  EXPECT_EQ(sign_extend(0x7FFF, 16), 32767);

  for (ByteOrder order : {ByteOrder::kLittleEndian, ByteOrder::kBigEndian}) {
    for (std::uint16_t start = 0; start < 64; ++start) {
      for (std::uint8_t len = 1; len <= 20; ++len) {
        const BitField f{start, len, order};
        if (bytes_needed(f) > 8) continue;
        if (order == ByteOrder::kLittleEndian && start + len > 64) continue;
        std::uint8_t buf[16];
        std::memset(buf, 0xA5, sizeof buf);
        const std::uint64_t v = (0x5A5A3C3Cull * (start + 1) * len) & ((1ull << len) - 1);
        insert_bits(buf, f, v);
        EXPECT_EQ(extract_bits(buf, f), v) << start << " " << int(len);
      }
    }
  }
}

TEST(proto_can_layout, shipped_bosch_mm7) {
  const CanLayout layout = CanLayout::load("bosch-mm7");
  EXPECT_EQ(layout.name, "bosch-mm7");
  ASSERT_EQ(layout.messages.size(), 3u);
  EXPECT_EQ(layout.messages[0].id, 0x174u);
  EXPECT_EQ(layout.messages[1].id, 0x178u);
  EXPECT_EQ(layout.messages[2].id, 0x17Cu);
  EXPECT_EQ(layout.sensors, ImuSample::kGyro | ImuSample::kAccel);
  for (const auto& m : layout.messages) EXPECT_TRUE(m.counter.has_value());
}

TEST(proto_can_layout, errors_name_the_key) {
  auto fails_with = [](const nlohmann::json& j, const std::string& what) {
    try {
      CanLayout::from_json(j, "test.json");
      ADD_FAILURE() << "no error for " << j.dump();
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const nlohmann::json sig = {{"name", "a"}, {"start_bit", 0}, {"length", 16}, {"unit", "deg/s"}, {"maps_to", "gyro_x"}};
  nlohmann::json j = {{"name", "t"}, {"messages", {{{"name", "M"}, {"id", "0x10"}, {"signals", {sig}}}}}};
  fails_with(j, "gyro is mapped on only some");
  j["messages"][0]["signals"][0]["unit"] = "furlong/s";
  fails_with(j, "test.json.messages[0].signals[0].unit");
  j["messages"][0]["signals"][0]["start_bit"] = 60;
  fails_with(j, "start_bit");
  j["messages"][0]["id"] = "0x900";
  fails_with(j, "messages[0].id");
  j["messages"][0]["colour"] = "red";
  fails_with(j, "messages[0]");
  EXPECT_THROW(CanLayout::load("no-such-layout"), ConfigError);
  EXPECT_THROW(CanLayout::load("/nonexistent/x.json"), ConfigError);
}

// A hand-built MM7.10 cycle: +10 deg/s yaw, -20 deg/s roll as sent (+20 right-handed),
// 5 deg/s pitch, ax 0.1 g, ay 0.5 g, az 1 g; counter 5.
struct Mm7Cycle {
  static std::uint16_t rate(double dps) { return static_cast<std::uint16_t>(std::lround((dps + 163.84) / 0.005)); }
  static std::uint16_t acc(double g) { return static_cast<std::uint16_t>(std::lround((g + 4.1768) / 0.000127465)); }
  static Bytes payload(std::uint16_t a, std::uint16_t b, int counter) {
    return {static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(a >> 8), 0, 0,
            static_cast<std::uint8_t>(b), static_cast<std::uint8_t>(b >> 8),
            static_cast<std::uint8_t>(counter & 0xF), 0};
  }
  static std::vector<CanFdFrame> frames(int counter) {
    return {frame(0x174, payload(rate(10), acc(0.5), counter)),
            frame(0x178, payload(rate(-20), acc(0.1), counter)),
            frame(0x17C, payload(rate(5), acc(1.0), counter))};
  }
};

TEST(proto_can_decoder, mm7_cycle_gives_one_sample) {
  CanDecoder d(CanLayout::load("bosch-mm7"));
  Collect c;
  const auto frames = Mm7Cycle::frames(5);
  EXPECT_EQ(Mm7Cycle::payload(Mm7Cycle::rate(10), 0, 5)[0], 0xD0);  // 34768 = 0x87D0
  d.feed_frame(frames[0], 100, c.sink);
  d.feed_frame(frames[1], 200, c.sink);
  EXPECT_TRUE(c.samples.empty());
  d.feed_frame(frames[2], 300, c.sink);
  ASSERT_EQ(c.samples.size(), 1u);
  const ImuSample& s = c.samples[0];
  EXPECT_EQ(s.time_ns, 300);
  EXPECT_EQ(s.present, ImuSample::kGyro | ImuSample::kAccel);
  // One count of the rate signal is 0.005 deg/s; of the accel 0.000127465 g.
  EXPECT_NEAR(s.gyro_radps[2], units::deg_to_rad(10), units::deg_to_rad(0.0025));
  EXPECT_NEAR(s.gyro_radps[0], units::deg_to_rad(20), units::deg_to_rad(0.0025));
  EXPECT_NEAR(s.gyro_radps[1], units::deg_to_rad(5), units::deg_to_rad(0.0025));
  EXPECT_NEAR(s.accel_mps2[0], 0.1 * units::kStandardGravity_mps2, 0.0000638 * 9.81);
  EXPECT_NEAR(s.accel_mps2[1], 0.5 * units::kStandardGravity_mps2, 0.0000638 * 9.81);
  EXPECT_NEAR(s.accel_mps2[2], 1.0 * units::kStandardGravity_mps2, 0.0000638 * 9.81);
  EXPECT_DOUBLE_EQ(s.gyro_radps[2], (34768 * 0.005 - 163.84) * units::kRadPerDeg);
  EXPECT_EQ(d.counters().frames, 3u);
  EXPECT_EQ(d.counters().samples, 1u);
}

TEST(proto_can_decoder, counters_must_match_within_a_cycle) {
  CanDecoder d(CanLayout::load("bosch-mm7"));
  Collect c;
  const auto a = Mm7Cycle::frames(1);
  const auto b = Mm7Cycle::frames(2);
  d.feed_frame(a[0], 1, c.sink);
  d.feed_frame(a[1], 2, c.sink);
  d.feed_frame(b[2], 3, c.sink);  // TX3 of the next cycle: cycle 1 is incomplete
  d.feed_frame(b[0], 4, c.sink);
  d.feed_frame(b[1], 5, c.sink);  // cycle 2 complete
  ASSERT_EQ(c.samples.size(), 1u);
  EXPECT_EQ(c.samples[0].time_ns, 5);
  EXPECT_EQ(d.counters().sequence_errors, 1u);
  // Counter wraps 15 -> 0 like any other change.
  for (int k = 14; k < 18; ++k) {
    for (const auto& f : Mm7Cycle::frames(k)) d.feed_frame(f, k, c.sink);
  }
  EXPECT_EQ(c.samples.size(), 5u);
  EXPECT_EQ(d.counters().sequence_errors, 1u);
}

TEST(proto_can_decoder, records_as_read_from_can_raw) {
  CanDecoder d(CanLayout::load("bosch-mm7"));
  Collect c;
  for (const auto& f : Mm7Cycle::frames(3)) {
    CanFrame classic;
    classic.can_id = f.can_id;
    classic.len = f.len;
    std::memcpy(classic.data, f.data, 8);
    d.feed(std::span(reinterpret_cast<const std::uint8_t*>(&classic), sizeof classic), 7, c.sink);
  }
  EXPECT_EQ(c.samples.size(), 1u);
  // The same frames as CAN FD records.
  for (const auto& f : Mm7Cycle::frames(4)) {
    d.feed(std::span(reinterpret_cast<const std::uint8_t*>(&f), sizeof f), 8, c.sink);
  }
  EXPECT_EQ(c.samples.size(), 2u);
  // Other ids, remote and error frames, short and oversize records.
  d.feed_frame(frame(0x123, Bytes(8, 0)), 9, c.sink);
  d.feed_frame(frame(0x174 | kCanRtrFlag, {}), 9, c.sink);
  d.feed_frame(frame(0x174, Bytes(4, 0)), 9, c.sink);
  CanFrame bad;
  bad.len = 9;
  d.feed(std::span(reinterpret_cast<const std::uint8_t*>(&bad), sizeof bad), 9, c.sink);
  const Bytes odd(20, 0);
  d.feed(odd, 9, c.sink);
  EXPECT_EQ(d.counters().unknown_messages, 2u);
  EXPECT_EQ(d.counters().malformed, 2u);
  EXPECT_EQ(d.counters().oversize, 1u);
  EXPECT_EQ(c.samples.size(), 2u);
}

TEST(proto_can_decoder, ids_configurable_for_the_mm5) {
  auto d = make_decoder("can", {{"layout", "bosch-mm7"}, {"ids", {{"TX1", "0x70"}, {"TX2", "0x80"}, {"TX3", "0x576"}}}});
  Collect c;
  auto frames = Mm7Cycle::frames(9);
  frames[0].can_id = 0x70;
  frames[1].can_id = 0x80;
  frames[2].can_id = 0x576;
  for (const auto& f : frames) d->feed(std::span(reinterpret_cast<const std::uint8_t*>(&f), sizeof f), 1, c.sink);
  EXPECT_EQ(c.samples.size(), 1u);
  EXPECT_THROW(make_decoder("can", {{"layout", "bosch-mm7"}, {"ids", {{"TX9", 1}}}}), ConfigError);
  EXPECT_THROW(make_decoder("can", nlohmann::json::object()), ConfigError);
}

TEST(proto_can_encoder, round_trip_quantised_like_the_device) {
  const CanLayout layout = CanLayout::load("bosch-mm7");
  CanEncoder enc(layout);
  CanDecoder dec(layout);
  Collect c;
  std::mt19937 rng(3);
  std::normal_distribution<double> rate(0, 1.0), acc(0, 15.0);
  std::vector<ImuSample> written;
  for (std::uint32_t k = 0; k < 200; ++k) {
    ImuSample s;
    s.present = ImuSample::kGyro | ImuSample::kAccel;
    s.gyro_radps = {rate(rng), rate(rng), rate(rng)};
    s.accel_mps2 = {acc(rng), acc(rng), acc(rng)};
    std::vector<CanFdFrame> frames;
    ASSERT_EQ(enc.encode(s, k & 0xF, frames), 3u);
    for (const auto& f : frames) dec.feed_frame(f, k, c.sink);
    written.push_back(s);
  }
  ASSERT_EQ(c.samples.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      // The sensor saturates at +-163.84 deg/s; the encoder clips there like the device.
      if (std::abs(written[i].gyro_radps[a]) < units::deg_to_rad(163.8)) {
        EXPECT_NEAR(c.samples[i].gyro_radps[a], written[i].gyro_radps[a], units::deg_to_rad(0.0025) + 1e-12);
      } else {
        EXPECT_NEAR(std::abs(c.samples[i].gyro_radps[a]), units::deg_to_rad(163.84), units::deg_to_rad(0.006));
      }
      if (std::abs(written[i].accel_mps2[a]) < 4.1 * units::kStandardGravity_mps2) {
        EXPECT_NEAR(c.samples[i].accel_mps2[a], written[i].accel_mps2[a], 0.0000638 * 9.80665 + 1e-12);
      }
    }
  }
  EXPECT_EQ(dec.counters().sequence_errors, 0u);
}

}  // namespace
}  // namespace imucal::protocol
