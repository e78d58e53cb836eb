// The MAVLink messages a companion exchanges with an autopilot (mavlink_link_messages.hpp): the
// payload layouts of common.xml, the decoder handing HEARTBEAT and COMMAND_ACK to its link
// observer, and the decoder taking samples from one IMU message only.
#include <gtest/gtest.h>

#include <vector>

#include "decoder_test_util.hpp"
#include "protocol/byte_order.hpp"
#include "protocol/mavlink_decoder.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/mavlink_link_messages.hpp"

namespace imucal::protocol {
namespace {

namespace mv = mavlink;
using test::Bytes;

struct Recorder final : LinkObserver {
  struct Seen {
    std::uint32_t id;
    std::uint8_t sysid, compid, version;
    Bytes payload;
  };
  std::vector<Seen> seen;
  void on_link_message(const LinkMessage& m) noexcept override {
    seen.push_back({m.id, m.source_system, m.source_component, m.version,
                    Bytes(m.payload.begin(), m.payload.end())});
  }
};

struct Samples final : SampleSink {
  std::vector<ImuSample> samples;
  void on_sample(const ImuSample& s) override { samples.push_back(s); }
};

TEST(proto_mavlink_link, set_message_interval_follows_command_long) {
  const auto p = mv::set_message_interval_payload(1, 1, mv::kMsgHighresImu, 5000.0, 2);
  // COMMAND_LONG: param1..param7 (float) at 0..24, command at 28, targets at 30 and 31,
  // confirmation at 32
  EXPECT_EQ(bytes::load_f32_le(p.data() + 0), 105.0f);
  EXPECT_EQ(bytes::load_f32_le(p.data() + 4), 5000.0f);
  for (int param = 3; param <= 7; ++param) EXPECT_EQ(bytes::load_f32_le(p.data() + 4 * (param - 1)), 0.0f);
  EXPECT_EQ(bytes::load_u16_le(p.data() + 28), 511);
  EXPECT_EQ(p[30], 1);
  EXPECT_EQ(p[31], 1);
  EXPECT_EQ(p[32], 2);
}

TEST(proto_mavlink_link, request_data_stream_layout) {
  const auto p = mv::request_data_stream_payload(7, 1, mv::kDataStreamRawSensors, 200, true);
  EXPECT_EQ(bytes::load_u16_le(p.data()), 200);
  EXPECT_EQ(p[2], 7);
  EXPECT_EQ(p[3], 1);
  EXPECT_EQ(p[4], 1);
  EXPECT_EQ(p[5], 1);
}

TEST(proto_mavlink_link, truncated_ack_and_heartbeat_are_zero_extended) {
  // MAVLink 2 drops trailing zeros: an ACK of 511 with result DENIED and no extensions
  const Bytes ack = {0xFF, 0x01, 0x02};
  const auto a = mv::parse_command_ack(ack);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->command, 511);
  EXPECT_EQ(a->result, 2);
  EXPECT_EQ(a->target_system, 0);
  EXPECT_EQ(mv::command_result_name(a->result), "MAV_RESULT_DENIED");
  const Bytes full = {0xFF, 0x01, 0x00, 0x00, 0, 0, 0, 0, 0xFE, 0xC2};
  const auto b = mv::parse_command_ack(full);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->target_system, 0xFE);
  EXPECT_EQ(b->target_component, 0xC2);
  EXPECT_FALSE(mv::parse_command_ack(Bytes(11, 0)));

  mv::Heartbeat h;
  h.custom_mode = 0x01020304;
  h.type = 2;
  h.autopilot = mv::kAutopilotPx4;
  h.base_mode = 81;
  h.system_status = 3;
  const auto hp = mv::heartbeat_payload(h);
  const auto back = mv::parse_heartbeat(std::span<const std::uint8_t>(hp.data(), 8));  // truncated
  ASSERT_TRUE(back);
  EXPECT_EQ(back->custom_mode, 0x01020304u);
  EXPECT_EQ(back->autopilot, mv::kAutopilotPx4);
  EXPECT_EQ(back->system_status, 3);
  EXPECT_EQ(back->mavlink_version, 0);  // the truncated byte
}

TEST(proto_mavlink_link, decoder_hands_verified_link_messages_to_its_observer) {
  MavlinkEncoderOptions o;
  o.sysid = 1;
  o.compid = 1;
  MavlinkEncoder encoder(o);
  Bytes stream;
  encoder.encode_heartbeat(stream);
  ImuSample s;
  s.time_ns = 1'000'000'000;
  s.present = ImuSample::kGyro | ImuSample::kAccel;
  encoder.encode_highres_imu(s, stream);
  const Bytes ack = {0xFF, 0x01, 0x00};
  encoder.encode_message(mv::kMsgCommandAck, mv::kCrcExtraCommandAck, ack, stream);
  Bytes corrupt;
  encoder.encode_message(mv::kMsgCommandAck, mv::kCrcExtraCommandAck, ack, corrupt);
  corrupt[corrupt.size() - 3] ^= 0x40;  // a payload bit: the checksum fails
  stream.insert(stream.end(), corrupt.begin(), corrupt.end());

  MavlinkDecoder decoder;
  Recorder recorder;
  Samples sink;
  decoder.observe_link(&recorder);
  for (std::uint8_t b : stream) decoder.feed(std::span<const std::uint8_t>(&b, 1), 0, sink);

  ASSERT_EQ(recorder.seen.size(), 2u);  // HEARTBEAT and the good ACK; not the IMU, not the bad ACK
  EXPECT_EQ(recorder.seen[0].id, mv::kMsgHeartbeat);
  EXPECT_EQ(recorder.seen[1].id, mv::kMsgCommandAck);
  EXPECT_EQ(recorder.seen[1].version, 2);
  EXPECT_EQ(recorder.seen[1].sysid, 1);
  const auto a = mv::parse_command_ack(recorder.seen[1].payload);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->command, 511);
  EXPECT_EQ(a->result, 0);
  EXPECT_EQ(sink.samples.size(), 1u);
  EXPECT_EQ(decoder.counters().unknown_messages, 2u);  // as before: frames without samples
  EXPECT_EQ(decoder.counters().checksum_errors, 1u);
}

TEST(proto_mavlink_link, take_only_keeps_one_imu_message) {
  MavlinkEncoder encoder;
  Bytes stream;
  for (int i = 0; i < 10; ++i) {
    ImuSample s;
    s.time_ns = 1'000'000'000 + i * 5'000'000;
    s.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
    encoder.encode_highres_imu(s, stream);
    if (i % 5 == 0) encoder.encode_scaled_imu(s, stream);  // an autopilot's default stream
  }
  MavlinkDecoder all;
  MavlinkDecoder one;
  one.take_only(mv::kMsgHighresImu);
  Samples from_all, from_one;
  all.feed(stream, 0, from_all);
  one.feed(stream, 0, from_one);
  EXPECT_EQ(from_all.samples.size(), 12u);  // each SCALED_IMU repeats a measurement
  EXPECT_EQ(from_one.samples.size(), 10u);
  EXPECT_EQ(one.counters().filtered, 2u);
  one.take_only(0);
  Samples again;
  one.feed(stream, 0, again);
  EXPECT_EQ(again.samples.size(), 12u);
}

}  // namespace
}  // namespace imucal::protocol
