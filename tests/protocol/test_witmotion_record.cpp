// WitMotion's combined records (0x55 0x61, Bluetooth and SD-card models), built by hand after
// the datasheet's layout: both lengths, the register replies, and noise that must not become
// samples.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "decoder_test_util.hpp"
#include "protocol/witmotion_record_decoder.hpp"

namespace {

using imucal::ImuSample;
using imucal::protocol::WitmotionOptions;
using imucal::protocol::WitmotionRecordDecoder;
using namespace imucal::protocol::test;

MakeDecoder make(WitmotionOptions o = {}) {
  return [o] { return std::make_unique<WitmotionRecordDecoder>(o); };
}

void put16(Bytes& b, int v) {
  b.push_back(static_cast<std::uint8_t>(v & 0xFF));
  b.push_back(static_cast<std::uint8_t>((v >> 8) & 0xFF));
}

// ax..az, wx..wz in counts; angles 0; with the SD card's time when `ms` >= 0.
Bytes record(std::array<int, 6> counts, int second = -1, int ms = 0) {
  Bytes b{0x55, 0x61};
  for (int c : counts) put16(b, c);
  for (int i = 0; i < 3; ++i) put16(b, 0);
  if (second >= 0) {
    for (int f : {26, 12, 20, 14, 30}) b.push_back(static_cast<std::uint8_t>(f));  // 2026-12-20 14:30
    b.push_back(static_cast<std::uint8_t>(second));
    put16(b, ms);
  }
  return b;
}

Bytes registers(int start, std::array<int, 8> values) {
  Bytes b{0x55, 0x71};
  put16(b, start);
  for (int v : values) put16(b, v);
  return b;
}

WitmotionOptions device_time() {
  WitmotionOptions o;
  o.time_source = WitmotionOptions::TimeSource::kDevice;
  return o;
}

TEST(proto_witmotion_record, the_datasheet_scales) {
  Bytes s = record({2048, 0, 2048, 16384, 0, -16384});
  const Bytes more = record({0, 0, 2048, 0, 0, 0});
  s.insert(s.end(), more.begin(), more.end());
  const Decoded d = decode_whole(make(), s);
  ASSERT_EQ(d.samples.size(), 2u);
  const ImuSample& a = d.samples[0];
  EXPECT_EQ(a.present, ImuSample::kGyro | ImuSample::kAccel);
  EXPECT_NEAR(a.accel_mps2[0], 1.0 * 9.80665, 1e-12);   // 2048 / 32768 * 16 g
  EXPECT_NEAR(a.gyro_radps[0], 1000.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(a.gyro_radps[2], -1000.0 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(d.counters.frames, 2u);
}

TEST(proto_witmotion_record, sd_card_records_carry_their_date_and_time) {
  Bytes s;
  for (int k = 0; k < 5; ++k) {
    const Bytes r = record({0, 0, 2048, k, 0, 0}, 7, 5 * k);
    s.insert(s.end(), r.begin(), r.end());
  }
  const Decoded d = decode_whole(make(device_time()), s);
  ASSERT_EQ(d.samples.size(), 5u);
  // 2026-12-20 14:30:07.005 UTC
  const std::int64_t day = 20807;  // days from 1970-01-01 to 2026-12-20
  EXPECT_EQ(d.samples[1].time_ns, ((day * 86400 + 14 * 3600 + 30 * 60 + 7) * 1000 + 5) * 1'000'000);
  EXPECT_EQ(d.samples[4].time_ns - d.samples[0].time_ns, 20'000'000);
  expect_split_invariant(make(device_time()), s, 50);
}

TEST(proto_witmotion_record, register_replies_give_the_magnetometer_and_the_temperature) {
  Bytes s = registers(0x3A, {210, -35, 420, 0, 0, 0, 0, 0});
  const Bytes t = registers(0x40, {2512, 0, 0, 0, 0, 0, 0, 0});
  s.insert(s.end(), t.begin(), t.end());
  for (int k = 0; k < 3; ++k) {
    const Bytes r = record({0, 0, 2048, 0, 0, 0});
    s.insert(s.end(), r.begin(), r.end());
  }
  const Decoded d = decode_whole(make(), s);
  ASSERT_EQ(d.samples.size(), 3u);
  ASSERT_TRUE(d.samples[0].has_mag());
  EXPECT_NEAR(d.samples[0].mag_uT[2], 42.0, 1e-12);  // 0.1 uT a count
  EXPECT_FALSE(d.samples[1].has_mag());              // the reply once, not repeated
  ASSERT_TRUE(d.samples[2].has_temperature());
  EXPECT_NEAR(d.samples[2].temperature_degC, 25.12, 1e-12);
}

TEST(proto_witmotion_record, noise_between_records_costs_only_the_record_before_it) {
  std::mt19937 rng(5);
  Bytes s;
  int expected = 0;
  for (int k = 0; k < 200; ++k) {
    const Bytes r = record({k, -k, 2048, 3 * k, 0, -k}, k % 60, 0);
    s.insert(s.end(), r.begin(), r.end());
    if (k % 20 == 19) {
      for (int i = 0; i < 37; ++i) s.push_back(static_cast<std::uint8_t>(rng() % 0x50));
    } else {
      ++expected;
    }
  }
  const Decoded d = decode_whole(make(device_time()), s);
  EXPECT_EQ(d.samples.size(), static_cast<std::size_t>(expected));
  expect_split_invariant(make(device_time()), Bytes(s.begin(), s.begin() + 700), 30);
}

TEST(proto_witmotion_record, foreign_bytes_give_no_samples) {
  std::mt19937 rng(9);
  Bytes noise(100000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  EXPECT_EQ(decode_whole(make(), noise).samples.size(), 0u);
}

// A 20-byte record whose wx reads 0x55 0x61 where a 28-byte record's successor would start:
// the date there is no date, so the record is not taken for a timed one.
TEST(proto_witmotion_record, a_short_record_is_not_mistaken_for_a_timed_one) {
  Bytes s;
  for (int k = 0; k < 4; ++k) {
    const Bytes r = record({0, 0, 2048, k == 1 ? 0x6155 : 100, 0, 0});
    s.insert(s.end(), r.begin(), r.end());
  }
  const Decoded d = decode_whole(make(), s);
  ASSERT_EQ(d.samples.size(), 4u);
  EXPECT_EQ(d.counters.discarded_bytes, 0u);
}

}  // namespace
