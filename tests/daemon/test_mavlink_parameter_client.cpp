// The daemon's side of the MAVLink parameter protocol (transport/mavlink_parameter_client.hpp):
// what it sends, and how it takes an autopilot that answers, refuses or stays silent. Time is
// passed in, so the waits are exact.
#include <gtest/gtest.h>

#include <vector>

#include "protocol/byte_order.hpp"
#include "transport/mavlink_parameter_client.hpp"

namespace imucal::transport {
namespace {

namespace mav = protocol::mavlink;
using Clock = MavlinkParameterClient::Clock;

struct Sent {
  std::uint32_t msgid;
  std::string id;
  float value;
};

struct Fixture {
  std::vector<Sent> sent;
  MavlinkParameterClient client{[this](std::uint32_t msgid, std::uint8_t, std::span<const std::uint8_t> p) {
    // PARAM_REQUEST_READ: id at 4; PARAM_SET: value at 0, id at 6
    const std::size_t at = msgid == mav::kMsgParamSet ? 6 : 4;
    const char* id = reinterpret_cast<const char*>(p.data() + at);
    sent.push_back({msgid, std::string(id, strnlen(id, 16)),
                    msgid == mav::kMsgParamSet ? protocol::bytes::load_f32_le(p.data()) : 0.0f});
  }};
  Clock::time_point t0 = Clock::now();
  mav::ParamValue answer(const std::string& id, float value) {
    mav::ParamValue v;
    v.id = id;
    v.value = value;
    v.type = mav::kParamTypeReal32;
    return v;
  }
};

TEST(mavlink_parameter_client, reads_four_at_a_time_and_lists_what_is_never_answered) {
  Fixture f;
  f.client.read(1, 1, {"A", "B", "C", "D", "E"}, f.t0, false);
  ASSERT_EQ(f.sent.size(), 4u);  // four in flight
  f.client.on_param_value(f.answer("A", 1.5f), f.t0);
  f.client.tick(f.t0);
  ASSERT_EQ(f.sent.size(), 5u);  // the fifth once one was answered
  EXPECT_EQ(f.sent.back().id, "E");
  for (const char* id : {"B", "C", "E"}) f.client.on_param_value(f.answer(id, 2.0f), f.t0);
  // D never answers: asked 3 times, 1 s apart, then listed
  for (int s = 1; s <= 3; ++s) f.client.tick(f.t0 + std::chrono::seconds(s));
  std::size_t asked_d = 0;
  for (const Sent& s : f.sent) asked_d += s.id == "D" ? 1 : 0;
  EXPECT_EQ(asked_d, 3u);
  EXPECT_FALSE(f.client.reading());
  const nlohmann::json st = f.client.status();
  EXPECT_EQ(st["read"], 4);
  EXPECT_EQ(st["unanswered"], nlohmann::json::array({"D"}));
  EXPECT_EQ(f.client.values().at("A"), 1.5);
}

TEST(mavlink_parameter_client, sets_one_at_a_time_confirmed_by_the_echo) {
  Fixture f;
  f.client.read(1, 1, {}, f.t0, false);
  ASSERT_TRUE(f.client.set({{"A", 0.25}, {"B", -1.0}, {"C", 3.0}}, f.t0));
  EXPECT_FALSE(f.client.set({{"X", 1.0}}, f.t0));  // one set at a time
  ASSERT_EQ(f.sent.size(), 1u);
  EXPECT_EQ(f.sent[0].msgid, mav::kMsgParamSet);
  EXPECT_EQ(f.sent[0].value, 0.25f);
  f.client.on_param_value(f.answer("A", 0.25f), f.t0);  // confirmed: B next
  ASSERT_EQ(f.sent.size(), 2u);
  EXPECT_EQ(f.sent[1].id, "B");
  // B refused: the autopilot answers with the value it kept, three times
  for (int k = 0; k < 3; ++k) f.client.on_param_value(f.answer("B", 7.0f), f.t0);
  ASSERT_EQ(f.sent.back().id, "C");
  // C: no answer at all
  for (int s = 1; s <= 3; ++s) f.client.tick(f.t0 + std::chrono::seconds(s));
  EXPECT_FALSE(f.client.setting());
  const nlohmann::json apply = f.client.status()["apply"];
  EXPECT_EQ(apply["stage"], "done");
  EXPECT_EQ(apply["confirmed"], nlohmann::json::array({"A"}));
  EXPECT_EQ(apply["rejected"]["B"], 7.0);
  EXPECT_EQ(apply["unanswered"], nlohmann::json::array({"C"}));
  std::size_t sets_of_b = 0;
  for (const Sent& s : f.sent) sets_of_b += s.id == "B" ? 1 : 0;
  EXPECT_EQ(sets_of_b, 3u);
}

TEST(mavlink_parameter_client, a_lost_link_ends_a_set_as_unanswered) {
  Fixture f;
  f.client.read(1, 1, {}, f.t0, false);
  ASSERT_TRUE(f.client.set({{"A", 1.0}, {"B", 2.0}}, f.t0));
  f.client.stop();
  EXPECT_FALSE(f.client.setting());
  EXPECT_EQ(f.client.status()["apply"]["unanswered"], nlohmann::json::array({"A", "B"}));
}

TEST(mavlink_parameter_client, integers_are_read_as_the_autopilot_encodes_them) {
  // PX4 copies an INT32's bytes into the float; ArduPilot sends the value as a float
  for (const bool bytewise : {true, false}) {
    Fixture f;
    f.client.read(1, 1, {"SENS_BOARD_ROT"}, f.t0, bytewise);
    mav::ParamValue v = f.answer("SENS_BOARD_ROT", bytewise ? 0.0f : 2.0f);
    v.type = 6;  // INT32
    v.bits = bytewise ? 2u : 0x40000000u;
    f.client.on_param_value(v, f.t0);
    EXPECT_EQ(f.client.values().at("SENS_BOARD_ROT"), 2.0) << bytewise;
  }
}

}  // namespace
}  // namespace imucal::transport
