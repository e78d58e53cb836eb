// WitMotion normal protocol: worked vector, framing errors, resync and the encoder round trip.
#include <gtest/gtest.h>

#include "decoder_test_util.hpp"
#include "imucal/core/error.hpp"
#include "protocol/witmotion_decoder.hpp"
#include "protocol/witmotion_encoder.hpp"
#include "core/units.hpp"

#include <nlohmann/json.hpp>

namespace imucal::protocol {
namespace {

using namespace test;
namespace wm = witmotion;

MakeDecoder make(WitmotionOptions o = {}) {
  return [o] { return std::make_unique<WitmotionDecoder>(o); };
}

// A WT901SD recording, resting flat: az = 2125 counts, 25.26 degC.
const Bytes kAccelFrame = hex("55 51 03 00 0B 00 4D 08 DE 09 F0");

TEST(proto_witmotion, worked_vector_from_real_recording) {
  EXPECT_EQ(wm::checksum(kAccelFrame.data()), 0xF0);
  EXPECT_EQ(wm::value(kAccelFrame.data(), 2), 2125);
  EXPECT_NEAR(wm::value(kAccelFrame.data(), 3) * wm::kTemperature_degC_per_count, 25.26, 1e-12);

  const Decoded d = decode_whole(make(), kAccelFrame, 777);
  ASSERT_EQ(d.samples.size(), 1u);
  const ImuSample& s = d.samples[0];
  EXPECT_EQ(s.present, ImuSample::kAccel | ImuSample::kTemperature);
  EXPECT_NEAR(s.temperature_degC, 25.26, 1e-12);
  EXPECT_EQ(s.time_ns, 777);
  const double g = units::kStandardGravity_mps2;
  EXPECT_NEAR(s.accel_mps2[2] / g, 1.0376, 5e-5);
  EXPECT_DOUBLE_EQ(s.accel_mps2[2], 2125.0 / 32768.0 * 16.0 * g);
  EXPECT_DOUBLE_EQ(s.accel_mps2[0], 3.0 / 32768.0 * 16.0 * g);
  EXPECT_DOUBLE_EQ(s.accel_mps2[1], 11.0 / 32768.0 * 16.0 * g);
  EXPECT_EQ(d.counters.frames, 1u);
  EXPECT_EQ(d.counters.samples, 1u);
  EXPECT_EQ(d.counters.resyncs, 0u);
  EXPECT_EQ(d.counters.bytes, 11u);
}

TEST(proto_witmotion, gyro_and_mag_scales) {
  Bytes stream;
  WitmotionEncoder::encode_frame(wm::kTypeGyro, {16384, -16384, 1, 0}, stream);
  WitmotionEncoder::encode_frame(wm::kTypeMag, {100, -200, 300, 0}, stream);
  WitmotionOptions o;
  o.mag_uT_per_count = 0.15;
  const Decoded d = decode_whole(make(o), stream);
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.samples[0].present, ImuSample::kGyro);
  EXPECT_DOUBLE_EQ(d.samples[0].gyro_radps[0], units::deg_to_rad(1000.0));
  EXPECT_DOUBLE_EQ(d.samples[0].gyro_radps[1], units::deg_to_rad(-1000.0));
  EXPECT_EQ(d.samples[1].present, ImuSample::kMag);
  EXPECT_DOUBLE_EQ(d.samples[1].mag_uT[2], 300 * 0.15);
}

TEST(proto_witmotion, ranges_from_configuration) {
  const WitmotionOptions o = WitmotionOptions::from_json(
      {{"accel_range_g", 4}, {"gyro_range_dps", 500}, {"mag_uT_per_count", 0.3}});
  EXPECT_EQ(o.accel_range_g, 4.0);
  EXPECT_EQ(o.gyro_range_dps, 500.0);
  const Decoded d = decode_whole(make(o), kAccelFrame);
  ASSERT_EQ(d.samples.size(), 1u);
  EXPECT_DOUBLE_EQ(d.samples[0].accel_mps2[2], 2125.0 / 32768.0 * 4.0 * units::kStandardGravity_mps2);
  EXPECT_THROW(WitmotionOptions::from_json({{"acc_range", 4}}), ConfigError);
  EXPECT_THROW(WitmotionOptions::from_json({{"gyro_range_dps", "big"}}), ConfigError);
  EXPECT_THROW(WitmotionOptions::from_json({{"time_source", "gps"}}), ConfigError);
}

TEST(proto_witmotion, bad_checksum_is_counted_and_skipped) {
  Bytes stream = kAccelFrame;
  stream[10] ^= 0x01;
  append(stream, kAccelFrame);
  const Decoded d = decode_whole(make(), stream);
  EXPECT_EQ(d.samples.size(), 1u);
  EXPECT_EQ(d.counters.checksum_errors, 1u);
  EXPECT_EQ(d.counters.resyncs, 1u);
  EXPECT_EQ(d.counters.discarded_bytes, 11u);
  EXPECT_EQ(d.counters.frames, 1u);
  expect_split_invariant(make(), stream);
}

TEST(proto_witmotion, every_corrupted_byte_is_rejected) {
  for (std::size_t i = 1; i < kAccelFrame.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      Bytes f = kAccelFrame;
      f[i] ^= static_cast<std::uint8_t>(1u << bit);
      const Decoded d = decode_whole(make(), f);
      EXPECT_TRUE(d.samples.empty()) << "byte " << i << " bit " << bit;
    }
  }
}

TEST(proto_witmotion, garbage_before_sync_and_two_frames_in_one_buffer) {
  Bytes stream = hex("00 FF 12 54 51");
  append(stream, kAccelFrame);
  append(stream, kAccelFrame);
  const Decoded d = decode_whole(make(), stream);
  EXPECT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.counters.resyncs, 1u);
  EXPECT_EQ(d.counters.discarded_bytes, 5u);
  EXPECT_EQ(d.counters.frames, 2u);
  EXPECT_EQ(d.counters.checksum_errors, 0u);
  expect_split_invariant(make(), stream);
}

TEST(proto_witmotion, other_frame_types_are_counted_as_unknown) {
  Bytes stream;
  WitmotionEncoder::encode_frame(wm::kTypeAngle, {1, 2, 3, 4}, stream);
  WitmotionEncoder::encode_frame(0x59, {1, 2, 3, 4}, stream);  // quaternion
  append(stream, kAccelFrame);
  const Decoded d = decode_whole(make(), stream);
  EXPECT_EQ(d.samples.size(), 1u);
  EXPECT_EQ(d.counters.frames, 3u);
  EXPECT_EQ(d.counters.unknown_messages, 2u);
}

TEST(proto_witmotion, false_frame_overlapping_a_real_one_loses_to_it) {
  // Noise that happens to form a valid frame ending inside the real frame that follows.
  const Bytes& real = kAccelFrame;
  Bytes fake = {wm::kSync, wm::kTypeGyro, 0x10, 0x20, 0x00, real[0], real[1], real[2], real[3],
                real[4]};
  unsigned sum = 0;
  for (auto b : fake) sum += b;
  fake[4] = static_cast<std::uint8_t>(real[5] - sum);  // make its checksum byte be real[5]
  ASSERT_EQ(wm::checksum(fake.data()), real[5]);
  Bytes stream(fake.begin(), fake.begin() + 5);
  append(stream, real);
  ASSERT_NE(stream[5 + 11 - 5], wm::kSync);  // the fake frame is not followed by another
  const Decoded d = decode_whole(make(), stream);
  ASSERT_EQ(d.samples.size(), 1u);
  EXPECT_EQ(d.samples[0].present, ImuSample::kAccel | ImuSample::kTemperature);
  EXPECT_EQ(d.counters.discarded_bytes, 5u);
  EXPECT_EQ(d.counters.resyncs, 1u);
  expect_split_invariant(make(), stream);
}

TEST(proto_witmotion, device_time_from_time_frames) {
  WitmotionOptions o;
  o.time_source = WitmotionOptions::TimeSource::kDevice;
  WitmotionEncoder enc(o);
  const std::int64_t t = 1'700'000'000'123'000'000;  // 2023-11-14 22:13:20.123 UTC
  Bytes stream = kAccelFrame;  // before any time frame: arrival time
  enc.encode_time(t, stream);
  append(stream, kAccelFrame);
  const Decoded d = decode_whole(make(o), stream, 42);
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.samples[0].time_ns, 42);
  EXPECT_EQ(d.samples[1].time_ns, t);
  EXPECT_EQ(d.counters.frames, 3u);
}

TEST(proto_witmotion, arrival_time_is_that_of_the_read_completing_the_frame) {
  auto dec = make()();
  std::vector<ImuSample> out;
  FunctionSink sink([&](const ImuSample& s) { out.push_back(s); });
  dec->feed(std::span(kAccelFrame).first(4), 100, sink);
  dec->feed(std::span(kAccelFrame).subspan(4), 200, sink);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].time_ns, 200);
}

TEST(proto_witmotion, frames_of_one_read_spread_over_the_time_the_read_covers) {
  // GIVEN ten frames gathered in one read that covers 0.1 s since the previous read
  Bytes ten;
  for (int k = 0; k < 10; ++k) append(ten, kAccelFrame);
  auto dec = make()();
  std::vector<ImuSample> out;
  FunctionSink sink([&](const ImuSample& s) { out.push_back(s); });
  dec->feed(ten, ArrivalSpan(1'000'000'000, 1'100'000'000), sink);

  // THEN each frame is stamped when its last byte came, on an even spread: 10 ms apart, the
  // last at the read's time (not ten samples with the read's time)
  ASSERT_EQ(out.size(), 10u);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(out[k].time_ns, 1'010'000'000 + 10'000'000LL * k) << k;
}

TEST(proto_witmotion, a_frame_split_over_two_spread_reads_takes_its_time_from_the_second) {
  // GIVEN a frame whose first 4 bytes end one read, and whose 7 others start a 22-byte read
  // covering [200, 420] ns
  Bytes second(kAccelFrame.begin() + 4, kAccelFrame.end());
  append(second, kAccelFrame);
  append(second, Bytes(kAccelFrame.begin(), kAccelFrame.begin() + 4));
  auto dec = make()();
  std::vector<ImuSample> out;
  FunctionSink sink([&](const ImuSample& s) { out.push_back(s); });
  dec->feed(std::span(kAccelFrame).first(4), 100, sink);
  dec->feed(second, ArrivalSpan(200, 420), sink);

  // THEN the split frame ends 7 bytes into the 22 (200 + 220 * 7/22 = 270 ns), the whole one
  // 18 bytes in (380 ns)
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].time_ns, 270);
  EXPECT_EQ(out[1].time_ns, 380);
}

TEST(proto_witmotion, encoder_round_trip_with_garbage_between_frames) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gyro(0.0, 3.0), accel(0.0, 40.0), mag(0.0, 50.0);
  std::uniform_int_distribution<int> gap(0, 12);
  const WitmotionOptions o;
  WitmotionEncoder enc(o);
  Bytes stream;
  std::vector<ImuSample> written;
  for (int i = 0; i < 400; ++i) {
    ImuSample s;
    s.present = static_cast<std::uint8_t>(1u << (i % 3));
    s.gyro_radps = {gyro(rng), gyro(rng), gyro(rng)};
    s.accel_mps2 = {accel(rng), accel(rng), accel(rng)};
    s.mag_uT = {mag(rng), mag(rng), mag(rng)};
    enc.encode(s, stream);
    written.push_back(s);
    append(stream, random_bytes(rng, static_cast<std::size_t>(gap(rng))));
  }
  const Decoded d = decode_whole(make(o), stream);
  ASSERT_EQ(d.samples.size(), written.size());
  const double accel_lsb = 16.0 * units::kStandardGravity_mps2 / 32768.0;
  const double gyro_lsb = units::deg_to_rad(2000.0) / 32768.0;
  for (std::size_t i = 0; i < written.size(); ++i) {
    const ImuSample& w = written[i];
    const ImuSample& r = d.samples[i];
    // the accelerometer's frame carries the temperature (the encoder's default, 25 °C)
    ASSERT_EQ(r.present, w.present | (w.has_accel() ? ImuSample::kTemperature : 0)) << i;
    if (w.has_accel()) {
      EXPECT_EQ(r.temperature_degC, 25.0) << i;
    }
    for (int k = 0; k < 3; ++k) {
      // Quantisation: half a count, unless the value saturated the int16 range.
      if (w.has_accel() && std::abs(w.accel_mps2[k]) < 15.9 * units::kStandardGravity_mps2) {
        EXPECT_NEAR(r.accel_mps2[k], w.accel_mps2[k], accel_lsb / 2 + 1e-12) << i;
      }
      if (w.has_gyro()) {
        EXPECT_NEAR(r.gyro_radps[k], w.gyro_radps[k], gyro_lsb / 2 + 1e-12) << i;
      }
      if (w.has_mag()) {
        EXPECT_NEAR(r.mag_uT[k], w.mag_uT[k], 0.05 + 1e-12) << i;
      }
    }
  }
  EXPECT_EQ(d.counters.samples, written.size());
  expect_split_invariant(make(o), std::span(stream).first(600), 50);
}

TEST(proto_witmotion, saturates_like_the_device) {
  ImuSample s;
  s.present = ImuSample::kAccel;
  s.accel_mps2 = {1e6, -1e6, 0};
  Bytes stream;
  WitmotionEncoder().encode(s, stream);
  EXPECT_EQ(wm::value(stream.data(), 0), 32767);
  EXPECT_EQ(wm::value(stream.data(), 1), -32768);
}

TEST(proto_witmotion, truncated_frame_at_end_of_input_is_discarded) {
  Bytes stream = kAccelFrame;
  append(stream, Bytes(kAccelFrame.begin(), kAccelFrame.begin() + 6));
  const Decoded d = decode_whole(make(), stream);
  EXPECT_EQ(d.samples.size(), 1u);
  EXPECT_EQ(d.counters.discarded_bytes, 6u);
}

}  // namespace
}  // namespace imucal::protocol
