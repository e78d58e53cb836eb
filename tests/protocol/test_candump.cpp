// candump -l log lines: reader, writer, the decoder over a log stream, and a cross-check of
// our writer against can-utils' own reader (log2long) when can-utils is installed.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "decoder_test_util.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/candump_decoder.hpp"
#include "protocol/candump_record.hpp"

namespace imucal::protocol {
namespace {

using namespace test;

TEST(proto_candump, parses_the_line_kinds) {
  CandumpRecord r;
  ASSERT_EQ(parse_candump_line("(1700000000.123456) can0 174#0011223344556677", r), CandumpLine::kFrame);
  EXPECT_EQ(r.time_ns, 1'700'000'000'123'456'000LL);
  EXPECT_STREQ(r.interface, "can0");
  EXPECT_EQ(r.frame.can_id, 0x174u);
  EXPECT_EQ(r.frame.len, 8u);
  EXPECT_EQ(r.frame.data[7], 0x77);
  EXPECT_FALSE(r.fd);

  ASSERT_EQ(parse_candump_line("(0000000001.000001) vcan1 12345678#DE.AD.BE.EF", r), CandumpLine::kFrame);
  EXPECT_EQ(r.frame.can_id, 0x12345678u | kCanEffFlag);
  EXPECT_EQ(r.frame.len, 4u);
  EXPECT_EQ(r.time_ns, 1'000'001'000LL);

  ASSERT_EQ(parse_candump_line("(1.5) can0 123#R", r), CandumpLine::kFrame);
  EXPECT_EQ(r.frame.can_id, 0x123u | kCanRtrFlag);
  EXPECT_EQ(r.time_ns, 1'500'000'000LL);
  ASSERT_EQ(parse_candump_line("(1.5) can0 123#R3", r), CandumpLine::kFrame);
  EXPECT_EQ(r.frame.len, 3u);

  ASSERT_EQ(parse_candump_line("(1.000000) can0 17C##1" + std::string(128, 'A'), r), CandumpLine::kFrame);
  EXPECT_TRUE(r.fd);
  EXPECT_EQ(r.frame.flags, kCanFdBrs);
  EXPECT_EQ(r.frame.len, 64u);

  ASSERT_EQ(parse_candump_line("(1.000000) can0 20000080#0000000000000000", r), CandumpLine::kFrame);
  EXPECT_EQ(r.frame.can_id, kCanErrFlag | 0x80u);
  ASSERT_EQ(parse_candump_line("(1.000000) can0 123#1122334455667788_C", r), CandumpLine::kFrame);
  ASSERT_EQ(parse_candump_line("(1.000000) can0 123#11 R", r), CandumpLine::kFrame);  // direction
  ASSERT_EQ(parse_candump_line("(1.000000) can0 123#\r", r), CandumpLine::kFrame);
  EXPECT_EQ(r.frame.len, 0u);

  EXPECT_EQ(parse_candump_line("", r), CandumpLine::kSkip);
  EXPECT_EQ(parse_candump_line("# a comment", r), CandumpLine::kSkip);
  EXPECT_EQ(parse_candump_line("DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)", r),
            CandumpLine::kSkip);

  for (const char* bad : {"(1.0) can0 1234#00", "(1.0) can0 800#00", "(1.0) can0 123#001", "1.0 can0 123#00",
                          "(1.0) can0 123#001122334455667788", "(1.0) can0", "(x.0) can0 123#00",
                          "(1.0)can0 123#00", "(1.0) can0 123#1122334455667788_3", "(1.0) can0 123##"}) {
    EXPECT_EQ(parse_candump_line(bad, r), CandumpLine::kInvalid) << bad;
  }
}

TEST(proto_candump, writer_round_trip) {
  std::mt19937 rng(5);
  for (int i = 0; i < 500; ++i) {
    CandumpRecord r;
    r.time_ns = 1'700'000'000'000'000'000LL + static_cast<std::int64_t>(rng() % 1'000'000'000) * 1000;
    std::strcpy(r.interface, i % 2 ? "can0" : "vcan12");
    r.fd = i % 5 == 0;
    r.frame.can_id = i % 3 ? (rng() & kCanSffMask) : ((rng() & kCanEffMask) | kCanEffFlag);
    r.frame.len = static_cast<std::uint8_t>(rng() % (r.fd ? 65 : 9));
    if (r.fd) r.frame.flags = static_cast<std::uint8_t>(rng() % 4);
    for (int k = 0; k < r.frame.len; ++k) r.frame.data[k] = static_cast<std::uint8_t>(rng());
    const std::string line = format_candump_line(r);
    CandumpRecord back;
    ASSERT_EQ(parse_candump_line(line, back), CandumpLine::kFrame) << line;
    EXPECT_EQ(back.time_ns, r.time_ns) << line;
    EXPECT_STREQ(back.interface, r.interface);
    EXPECT_EQ(back.fd, r.fd);
    EXPECT_EQ(back.frame.can_id, r.frame.can_id) << line;
    EXPECT_EQ(back.frame.len, r.frame.len) << line;
    EXPECT_EQ(std::memcmp(back.frame.data, r.frame.data, r.frame.len), 0) << line;
  }
  CandumpRecord r;
  r.time_ns = 1'700'000'000'123'456'000LL;
  std::strcpy(r.interface, "can0");
  r.frame.can_id = 0x174;
  r.frame.len = 8;
  const std::uint8_t data[8] = {0x00, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77};
  std::memcpy(r.frame.data, data, 8);
  EXPECT_EQ(format_candump_line(r), "(1700000000.123456) can0 174#0011223344556677");
}

std::string mm7_log(int cycles, bool with_noise) {
  // can-utils readers stop at a comment line, so only noisy logs carry one.
  const CanLayout layout = CanLayout::load("bosch-mm7");
  CanEncoder enc(layout);
  std::string log = with_noise ? "# candump -l capture\n" : "";
  std::int64_t t = 1'700'000'000'000'000'000LL;
  for (int k = 0; k < cycles; ++k) {
    ImuSample s;
    s.present = ImuSample::kGyro | ImuSample::kAccel;
    s.gyro_radps = {0.01 * k, -0.02 * k, 0.5};
    s.accel_mps2 = {0.1, 0.2, 9.8};
    std::vector<CanFdFrame> frames;
    enc.encode(s, static_cast<std::uint32_t>(k & 0xF), frames);
    for (const auto& f : frames) {
      CandumpRecord r;
      r.time_ns = (t += 1'000'000);
      std::strcpy(r.interface, "can0");
      r.frame = f;
      log += format_candump_line(r) + "\n";
      if (with_noise && k % 7 == 3) log += "(1700000000.000000) can0 3FF#0102\n";  // other traffic
    }
    if (with_noise && k % 11 == 5) log += "DROPCOUNT: dropped 1 CAN frame on 'can0' socket (total drops 1)\n";
    if (with_noise && k % 13 == 6) log += "garbage \x01\x02 line\r\n";
  }
  return log;
}

MakeDecoder make_candump(std::string interface = {}) {
  const CanLayout layout = CanLayout::load("bosch-mm7");
  return [layout, interface] { return std::make_unique<CandumpDecoder>(layout, interface); };
}

TEST(proto_candump_decoder, decodes_a_log_with_its_own_times) {
  const std::string log = mm7_log(40, true);
  const Bytes bytes(log.begin(), log.end());
  const Decoded d = decode_whole(make_candump(), bytes, 999);
  ASSERT_EQ(d.samples.size(), 40u);
  EXPECT_EQ(d.samples[0].time_ns, 1'700'000'000'000'000'000LL + 3'000'000);  // its TX3 line
  EXPECT_NEAR(d.samples[10].gyro_radps[0], 0.1, 1e-4);
  EXPECT_EQ(d.counters.malformed, 3u);          // the garbage lines
  EXPECT_EQ(d.counters.unknown_messages, 18u);  // 0x3FF frames (3 per 7th cycle)
  EXPECT_EQ(d.counters.sequence_errors, 0u);
  expect_split_invariant(make_candump(), std::span(bytes).first(1200), 30);
  // Interface filter.
  const Decoded other = decode_whole(make_candump("can1"), bytes);
  EXPECT_EQ(other.samples.size(), 0u);
  EXPECT_EQ(other.counters.filtered, 120u + 18u);
}

TEST(proto_candump_decoder, overlong_line_is_oversize) {
  std::string log = "(1.0) can0 174#" + std::string(600, '0') + "\n" + mm7_log(2, false);
  const Bytes bytes(log.begin(), log.end());
  const Decoded d = decode_whole(make_candump(), bytes);
  EXPECT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.counters.oversize, 1u);
  EXPECT_EQ(d.counters.resyncs, 1u);
  expect_split_invariant(make_candump(), bytes, 20);
}

// can-utils' log2long reads our log: same ids and payloads.
TEST(proto_candump, can_utils_reads_our_log) {
  if (std::system("command -v log2long >/dev/null 2>&1") != 0) GTEST_SKIP() << "can-utils not installed";
  const std::filesystem::path dir = std::filesystem::path(IMUCAL_BINARY_DIR) / "candump_check";
  std::filesystem::create_directories(dir);
  const std::string log = mm7_log(5, false);
  std::ofstream(dir / "in.log") << log;
  const std::string cmd = "log2long < '" + (dir / "in.log").string() + "' > '" + (dir / "out.txt").string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream out(dir / "out.txt");
  std::istringstream in(log);
  std::string ours, theirs;
  int lines = 0;
  while (std::getline(in, ours) && std::getline(out, theirs)) {
    CandumpRecord r;
    ASSERT_EQ(parse_candump_line(ours, r), CandumpLine::kFrame);
    char id[16];
    std::snprintf(id, sizeof id, "%X", r.frame.can_id & kCanSffMask);
    EXPECT_NE(theirs.find(id), std::string::npos) << theirs;
    EXPECT_NE(theirs.find("[" + std::to_string(r.frame.len) + "]"), std::string::npos) << theirs;
    char byte[4];
    std::snprintf(byte, sizeof byte, "%02X", r.frame.data[0]);
    EXPECT_NE(theirs.find(byte), std::string::npos) << theirs;
    ++lines;
  }
  EXPECT_EQ(lines, 15);
}

}  // namespace
}  // namespace imucal::protocol
