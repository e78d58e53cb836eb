// The WitMotion configuration commands (witmotion_commands.hpp) as the WT901 datasheet writes
// them, the return-rate and bit-rate codes, and the decoder handing a register-read reply to
// its link observer.
#include <gtest/gtest.h>

#include <vector>

#include "decoder_test_util.hpp"
#include "protocol/witmotion_commands.hpp"
#include "protocol/witmotion_decoder.hpp"

namespace imucal::protocol {
namespace {

namespace wm = witmotion;
using test::Bytes;

Bytes bytes_of(const wm::Command& c) { return Bytes(c.begin(), c.end()); }

TEST(proto_witmotion_commands, byte_sequences_of_the_datasheet) {
  EXPECT_EQ(bytes_of(wm::unlock()), (Bytes{0xFF, 0xAA, 0x69, 0x88, 0xB5}));
  EXPECT_EQ(bytes_of(wm::save()), (Bytes{0xFF, 0xAA, 0x00, 0x00, 0x00}));
  EXPECT_EQ(bytes_of(wm::write_register(wm::kRegContent, wm::kCalibrationContent)),
            (Bytes{0xFF, 0xAA, 0x02, 0x17, 0x00}));
  EXPECT_EQ(bytes_of(wm::write_register(wm::kRegReturnRate, 0x0B)), (Bytes{0xFF, 0xAA, 0x03, 0x0B, 0x00}));
  EXPECT_EQ(bytes_of(wm::write_register(wm::kRegBaud, 0x06)), (Bytes{0xFF, 0xAA, 0x04, 0x06, 0x00}));
  EXPECT_EQ(bytes_of(wm::read_registers(wm::kRegContent)), (Bytes{0xFF, 0xAA, 0x27, 0x02, 0x00}));
}

TEST(proto_witmotion_commands, the_slowest_return_rate_that_is_enough) {
  EXPECT_EQ(wm::return_rate_for(200.0)->code, 0x0B);
  EXPECT_EQ(wm::return_rate_for(150.0)->code, 0x0B);  // 125 Hz (0x0A) is the WT931's only
  EXPECT_EQ(wm::return_rate_for(100.0)->code, 0x09);
  EXPECT_EQ(wm::return_rate_for(12.5)->code, 0x07);
  EXPECT_EQ(wm::return_rate_for(12.5)->hz, 20.0);
  EXPECT_EQ(wm::return_rate_for(10.0)->code, 0x06);
  EXPECT_FALSE(wm::return_rate_for(200.5));
}

TEST(proto_witmotion_commands, bit_rate_codes) {
  EXPECT_EQ(wm::baud_code(4800), 0x01);
  EXPECT_EQ(wm::baud_code(9600), 0x02);
  EXPECT_EQ(wm::baud_code(115200), 0x06);
  EXPECT_EQ(wm::baud_code(921600), 0x09);
  EXPECT_FALSE(wm::baud_code(100000));
}

TEST(proto_witmotion_commands, register_reply_reaches_the_link_observer) {
  struct Recorder final : LinkObserver {
    std::vector<Bytes> replies;
    void on_link_message(const LinkMessage& m) noexcept override {
      if (m.id == wm::kTypeRegisterReply) replies.emplace_back(m.payload.begin(), m.payload.end());
    }
  };
  // 55 5F, RSW 0x0017, RRATE 0x000B, BAUD 0x0006, AXOFFSET 0, sum
  Bytes reply = {0x55, 0x5F, 0x17, 0x00, 0x0B, 0x00, 0x06, 0x00, 0x00, 0x00};
  unsigned sum = 0;
  for (std::uint8_t b : reply) sum += b;
  reply.push_back(static_cast<std::uint8_t>(sum));
  Bytes corrupt = reply;
  corrupt[4] ^= 1;
  Bytes stream = corrupt;
  stream.insert(stream.end(), reply.begin(), reply.end());

  WitmotionDecoder decoder;
  Recorder recorder;
  decoder.observe_link(&recorder);
  struct Nothing final : SampleSink {
    void on_sample(const ImuSample&) override {}
  } sink;
  decoder.feed(stream, 0, sink);
  decoder.finish(sink);
  ASSERT_EQ(recorder.replies.size(), 1u);  // the corrupt one fails its checksum
  EXPECT_EQ(recorder.replies[0], (Bytes{0x17, 0x00, 0x0B, 0x00, 0x06, 0x00, 0x00, 0x00}));
}

}  // namespace
}  // namespace imucal::protocol
