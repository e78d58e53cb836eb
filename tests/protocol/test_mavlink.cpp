// MAVLink v1/v2 and .tlog: the worked vector, CRC, truncation, signing, filters, framing
// errors, resync, and a stream written by an independent implementation (node-mavlink).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <random>
#include <vector>

#include <nlohmann/json.hpp>

#include "decoder_test_util.hpp"
#include "imucal/core/error.hpp"
#include "protocol/byte_order.hpp"
#include "protocol/mavlink_crc.hpp"
#include "protocol/mavlink_decoder.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/tlog_decoder.hpp"

namespace imucal::protocol {
namespace {

using namespace test;
namespace mv = mavlink;

MakeDecoder make(MavlinkOptions o = {}) {
  return [o] { return std::make_unique<MavlinkDecoder>(o); };
}
MakeDecoder make_tlog(MavlinkOptions o = {}) {
  return [o] { return std::make_unique<TlogDecoder>(o); };
}

// MAVLink v1 RAW_IMU from a real flight log.
const Bytes kRawImuV1 = hex(
    "FE 1A FB 01 01 1B 5A 3A 46 24 00 00 00 00 21 00 F6 FF 19 FC F7 FF 03 00 19 FF 6E FF 60 FF "
    "E3 FD 5C 7A");

ImuSample full_sample(std::int64_t time_ns, double k = 1.0) {
  ImuSample s;
  s.time_ns = time_ns;
  s.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
  s.gyro_radps = {0.1 * k, -0.2 * k, 0.3 * k};
  s.accel_mps2 = {0.5 * k, -9.7 * k, 1.25 * k};
  s.mag_uT = {20.0 * k, -5.0 * k, 43.0 * k};
  return s;
}

TEST(proto_mavlink_crc, check_value_and_reference_step) {
  const char* text = "123456789";
  // CRC-16/MCRF4XX check value.
  EXPECT_EQ(mv::crc16(reinterpret_cast<const std::uint8_t*>(text), 9), 0x6F91);
  std::uint16_t crc = mv::kCrcInit;
  for (int i = 0; i < 9; ++i) crc = mv::crc_accumulate(static_cast<std::uint8_t>(text[i]), crc);
  EXPECT_EQ(crc, 0x6F91);
}

TEST(proto_mavlink_crc, sliced_crc_equals_the_reference_step_at_every_length_and_start) {
  std::mt19937 rng(3);
  std::vector<std::uint8_t> bytes(300);
  for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
  for (std::size_t size = 0; size <= bytes.size(); ++size) {
    const auto init = static_cast<std::uint16_t>(rng());
    std::uint16_t reference = init;
    for (std::size_t i = 0; i < size; ++i) reference = mv::crc_accumulate(bytes[i], reference);
    ASSERT_EQ(mv::crc16(bytes.data(), size, init), reference) << "size " << size;
  }
}

TEST(proto_mavlink, worked_vector_raw_imu_v1) {
  std::uint16_t crc = mv::crc16(kRawImuV1.data() + 1, 5 + 26);
  const std::uint8_t extra = 144;
  crc = mv::crc16(&extra, 1, crc);
  EXPECT_EQ(crc, 0x7A5C);

  const Decoded d = decode_whole(make(), kRawImuV1);
  ASSERT_EQ(d.samples.size(), 1u);
  const ImuSample& s = d.samples[0];
  EXPECT_EQ(s.time_ns, 608582234LL * 1000);
  EXPECT_EQ(s.present, ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag);
  // Default RAW_IMU scale: mG, mrad/s, mgauss.
  EXPECT_DOUBLE_EQ(s.accel_mps2[0], 33 * mv::kMps2PerMilliG);
  EXPECT_DOUBLE_EQ(s.accel_mps2[1], -10 * mv::kMps2PerMilliG);
  EXPECT_DOUBLE_EQ(s.accel_mps2[2], -999 * mv::kMps2PerMilliG);
  EXPECT_DOUBLE_EQ(s.gyro_radps[0], -9e-3);
  EXPECT_DOUBLE_EQ(s.gyro_radps[1], 3e-3);
  EXPECT_DOUBLE_EQ(s.gyro_radps[2], -231e-3);
  EXPECT_DOUBLE_EQ(s.mag_uT[0], -14.6);
  EXPECT_DOUBLE_EQ(s.mag_uT[1], -16.0);
  EXPECT_DOUBLE_EQ(s.mag_uT[2], -54.1);
  EXPECT_EQ(d.counters.frames, 1u);
  EXPECT_EQ(d.counters.samples, 1u);
  EXPECT_EQ(d.counters.checksum_errors, 0u);
  expect_split_invariant(make(), kRawImuV1);
}

TEST(proto_mavlink, raw_imu_scale_from_configuration) {
  const MavlinkOptions o = MavlinkOptions::from_json(
      {{"raw_imu", {{"gyro_radps_per_count", 0.5}, {"accel_mps2_per_count", 2.0},
                    {"mag_uT_per_count", 3.0}}}});
  const Decoded d = decode_whole(make(o), kRawImuV1);
  ASSERT_EQ(d.samples.size(), 1u);
  EXPECT_DOUBLE_EQ(d.samples[0].gyro_radps[2], -231 * 0.5);
  EXPECT_DOUBLE_EQ(d.samples[0].accel_mps2[2], -999 * 2.0);
  EXPECT_DOUBLE_EQ(d.samples[0].mag_uT[2], -541 * 3.0);
}

TEST(proto_mavlink, options_are_checked) {
  EXPECT_THROW(MavlinkOptions::from_json({{"sysid", 300}}), ConfigError);
  EXPECT_THROW(MavlinkOptions::from_json({{"messages", {"attitude"}}}), ConfigError);
  EXPECT_THROW(MavlinkOptions::from_json({{"sys_id", 1}}), ConfigError);
  EXPECT_THROW(MavlinkOptions::from_json({{"raw_imu", {{"gyro", 1}}}}), ConfigError);
  try {
    MavlinkOptions::from_json({{"imu", -1}});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mavlink.imu"), std::string::npos) << e.what();
  }
}

// Every message in both versions, truncated and not, signed and not, decodes to the sample.
TEST(proto_mavlink, encoder_round_trip_all_forms) {
  for (int version : {1, 2}) {
    for (bool truncate : {true, false}) {
      for (bool sign : {false, true}) {
        if (version == 1 && (sign || !truncate)) continue;
        MavlinkEncoderOptions eo;
        eo.version = version;
        eo.truncate = truncate;
        eo.sign = sign;
        MavlinkEncoder enc(eo);
        Bytes stream;
        ImuSample s = full_sample(123'000'000);
        s.gyro_radps[2] = 0.0;  // trailing zeros are what truncation drops
        s.mag_uT[2] = 0.0;
        enc.encode_highres_imu(s, stream);
        enc.encode_scaled_imu(s, stream, 0);
        enc.encode_raw_imu(s, stream);
        enc.encode_heartbeat(stream);
        const std::string what = "v" + std::to_string(version) + (truncate ? " trunc" : "") +
                                 (sign ? " signed" : "");
        const Decoded d = decode_whole(make(), stream);
        ASSERT_EQ(d.samples.size(), 3u) << what;
        EXPECT_EQ(d.counters.frames, 4u) << what;
        EXPECT_EQ(d.counters.unknown_messages, 1u) << what;  // HEARTBEAT
        EXPECT_EQ(d.counters.resyncs, 0u) << what;
        for (const ImuSample& r : d.samples) {
          EXPECT_EQ(r.time_ns, 123'000'000) << what;
          for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(r.gyro_radps[k], s.gyro_radps[k], 0.5e-3) << what;
            EXPECT_NEAR(r.accel_mps2[k], s.accel_mps2[k], 0.5 * mv::kMps2PerMilliG) << what;
            EXPECT_NEAR(r.mag_uT[k], s.mag_uT[k], 0.05) << what;
          }
        }
        expect_split_invariant(make(), stream, 20);
      }
    }
  }
}

TEST(proto_mavlink, truncated_payload_is_zero_padded) {
  MavlinkEncoder enc;
  Bytes stream;
  ImuSample s;
  s.time_ns = 5'000'000;
  s.present = ImuSample::kAccel | ImuSample::kGyro | ImuSample::kMag;
  s.accel_mps2 = {0.0, 0.0, 9.80665};  // everything after zacc is zero
  enc.encode_scaled_imu(s, stream);
  ASSERT_EQ(stream[1], 10u);  // time_boot_ms (4) + xacc, yacc, zacc (6)
  const Decoded d = decode_whole(make(), stream);
  ASSERT_EQ(d.samples.size(), 1u);
  EXPECT_DOUBLE_EQ(d.samples[0].accel_mps2[2], 1000 * mv::kMps2PerMilliG);
  EXPECT_EQ(d.samples[0].gyro_radps, (Vec3d{0, 0, 0}));
}

TEST(proto_mavlink, highres_honours_fields_updated) {
  MavlinkEncoder enc;
  Bytes stream;
  ImuSample s = full_sample(1'000'000);
  s.present = ImuSample::kGyro;
  enc.encode_highres_imu(s, stream);
  s.present = ImuSample::kMag | ImuSample::kAccel;
  enc.encode_highres_imu(s, stream);
  s.present = 0;
  enc.encode_highres_imu(s, stream);
  const Decoded d = decode_whole(make(), stream);
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.samples[0].present, ImuSample::kGyro);
  EXPECT_EQ(d.samples[1].present, ImuSample::kMag | ImuSample::kAccel);
  EXPECT_NEAR(d.samples[1].mag_uT[2], 43.0, 1e-4);  // gauss on the wire
  EXPECT_EQ(d.counters.frames, 3u);
  EXPECT_EQ(d.counters.samples, 2u);
}

// The temperature rides with the sample in every IMU message of MAVLink 2; SCALED_IMU* and
// RAW_IMU spell "none" as 0 (and 0 °C as 0.01 °C), HIGHRES_IMU by its fields_updated bit.
TEST(proto_mavlink, temperature_is_decoded_where_the_message_carries_it) {
  MavlinkEncoder enc;
  Bytes stream;
  ImuSample s = full_sample(2'000'000);
  s.present |= ImuSample::kTemperature;
  s.temperature_degC = 41.37;
  enc.encode_highres_imu(s, stream);
  enc.encode_scaled_imu(s, stream, 1);
  enc.encode_raw_imu(s, stream);
  s.temperature_degC = 0.0;  // sent as 1 cdegC
  enc.encode_scaled_imu(s, stream, 0);
  s.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;  // none reported
  enc.encode_highres_imu(s, stream);
  enc.encode_raw_imu(s, stream);
  MavlinkOptions first_imu;
  first_imu.imu = 0;
  const Decoded d0 = decode_whole(make(first_imu), stream);
  MavlinkOptions second;
  second.imu = 1;
  const Decoded d1 = decode_whole(make(second), stream);
  ASSERT_EQ(d0.samples.size(), 5u);
  ASSERT_EQ(d1.samples.size(), 1u);
  EXPECT_TRUE(d0.samples[0].has_temperature());
  EXPECT_FLOAT_EQ(static_cast<float>(d0.samples[0].temperature_degC), 41.37f);  // a float on the wire
  EXPECT_TRUE(d1.samples[0].has_temperature());
  EXPECT_DOUBLE_EQ(d1.samples[0].temperature_degC, 4137 * mv::kDegCPerCentiDegC);
  EXPECT_TRUE(d0.samples[1].has_temperature());
  EXPECT_DOUBLE_EQ(d0.samples[1].temperature_degC, 4137 * mv::kDegCPerCentiDegC);
  EXPECT_TRUE(d0.samples[2].has_temperature());
  EXPECT_DOUBLE_EQ(d0.samples[2].temperature_degC, 0.01);
  EXPECT_FALSE(d0.samples[3].has_temperature());
  EXPECT_FALSE(d0.samples[4].has_temperature());
}

TEST(proto_mavlink, system_component_and_imu_filters) {
  Bytes stream;
  for (int sys : {1, 2}) {
    MavlinkEncoderOptions eo;
    eo.sysid = static_cast<std::uint8_t>(sys);
    MavlinkEncoder enc(eo);
    enc.encode_scaled_imu(full_sample(sys * 1'000'000), stream, 0);
    enc.encode_scaled_imu(full_sample(sys * 1'000'000), stream, 1);
    enc.encode_raw_imu(full_sample(sys * 1'000'000), stream, 2);
  }
  MavlinkOptions o;
  o.sysid = 2;
  o.imu = 1;
  Decoded d = decode_whole(make(o), stream);
  ASSERT_EQ(d.samples.size(), 1u);
  EXPECT_EQ(d.samples[0].time_ns, 2'000'000);
  EXPECT_EQ(d.counters.filtered, 5u);
  o = {};
  o.compid = 9;
  d = decode_whole(make(o), stream);
  EXPECT_EQ(d.samples.size(), 0u);
  EXPECT_EQ(d.counters.filtered, 6u);
  o = MavlinkOptions::from_json({{"messages", {"raw_imu"}}, {"imu", 2}});
  d = decode_whole(make(o), stream);
  EXPECT_EQ(d.samples.size(), 2u);
}

TEST(proto_mavlink, bad_crc_is_counted_and_every_corruption_rejected) {
  MavlinkEncoder enc;
  Bytes frame;
  enc.encode_scaled_imu(full_sample(1'000'000), frame);
  for (std::size_t i = 0; i < frame.size(); ++i) {
    Bytes f = frame;
    f[i] ^= 0x10;
    const Decoded d = decode_whole(make(), f);
    EXPECT_TRUE(d.samples.empty()) << "byte " << i;
  }
  Bytes stream = frame;
  stream[12] ^= 0x01;
  append(stream, frame);
  const Decoded d = decode_whole(make(), stream);
  EXPECT_EQ(d.samples.size(), 1u);
  EXPECT_EQ(d.counters.checksum_errors, 1u);
  EXPECT_EQ(d.counters.resyncs, 1u);
  EXPECT_EQ(d.counters.discarded_bytes, frame.size());
  expect_split_invariant(make(), stream);
}

TEST(proto_mavlink, maximum_length_claim_is_oversize) {
  // A SCALED_IMU header claiming 255 payload bytes (the message has at most 24).
  Bytes stream = hex("FD FF 00 00 00 01 01 1A 00 00");
  MavlinkEncoder enc;
  enc.encode_scaled_imu(full_sample(1'000'000), stream);
  const Decoded d = decode_whole(make(), stream);
  EXPECT_EQ(d.samples.size(), 1u);
  EXPECT_EQ(d.counters.oversize, 1u);
  EXPECT_EQ(d.counters.resyncs, 1u);
  EXPECT_EQ(d.counters.discarded_bytes, 10u);
  expect_split_invariant(make(), stream);
}

TEST(proto_mavlink, garbage_before_sync_and_two_frames_in_one_buffer) {
  Bytes stream = hex("00 11 22 FE 03");  // includes a start marker with nonsense after it
  append(stream, kRawImuV1);
  append(stream, kRawImuV1);
  const Decoded d = decode_whole(make(), stream);
  EXPECT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.counters.frames, 2u);
  EXPECT_EQ(d.counters.resyncs, 1u);
  EXPECT_EQ(d.counters.discarded_bytes, 5u);
  expect_split_invariant(make(), stream);
}

TEST(proto_mavlink, unknown_dialect_messages_are_skipped_whole) {
  MavlinkEncoder enc;
  Bytes stream;
  // msgid 150 (ArduPilot SENSOR_OFFSETS) is not in common.xml: no CRC_EXTRA to verify with.
  const Bytes payload(42, 0x5A);
  enc.encode_message(150, 134, payload, stream);
  enc.encode_scaled_imu(full_sample(1'000'000), stream);
  enc.encode_message(150, 134, payload, stream);
  enc.encode_scaled_imu(full_sample(2'000'000), stream);
  const Decoded d = decode_whole(make(), stream);
  EXPECT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.counters.unknown_messages, 2u);
  EXPECT_EQ(d.counters.frames, 4u);
  EXPECT_EQ(d.counters.resyncs, 0u);
  expect_split_invariant(make(), stream);
  // Declared as a dialect message, it is verified too.
  MavlinkOptions o = MavlinkOptions::from_json(
      {{"extra_messages", {{{"id", 150}, {"crc_extra", 134}, {"max_length", 42}}}}});
  const Decoded verified = decode_whole(make(o), stream);
  EXPECT_EQ(verified.counters.unknown_messages, 2u);
  EXPECT_EQ(verified.samples.size(), 2u);
}

TEST(proto_mavlink, unverifiable_length_never_hides_a_real_frame) {
  // A start marker in noise followed by an unknown id claiming 200 bytes: the real frame
  // after it lies inside that claim and must still be found.
  Bytes stream = hex("FE C8 00 01 01 99");
  MavlinkEncoder enc;
  enc.encode_scaled_imu(full_sample(1'000'000), stream);
  append(stream, Bytes(210, 0x00));
  enc.encode_scaled_imu(full_sample(2'000'000), stream);
  const Decoded d = decode_whole(make(), stream);
  EXPECT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.counters.unknown_messages, 0u);
  expect_split_invariant(make(), stream, 20);
}

TEST(proto_mavlink, random_noise_between_frames_decodes_exactly) {
  std::mt19937 rng(99);
  MavlinkEncoderOptions eo;
  Bytes stream;
  std::vector<std::int64_t> written;
  std::uniform_int_distribution<int> gap(0, 30), which(0, 3);
  for (int i = 0; i < 500; ++i) {
    eo.version = which(rng) == 0 ? 1 : 2;
    MavlinkEncoder enc(eo);
    const ImuSample s = full_sample(1'000'000LL * (i + 1), 1.0 + i * 0.01);
    switch (which(rng)) {
      case 0: enc.encode_highres_imu(s, stream); written.push_back(s.time_ns); break;
      case 1: enc.encode_scaled_imu(s, stream); written.push_back(s.time_ns); break;
      case 2: enc.encode_raw_imu(s, stream); written.push_back(s.time_ns); break;
      default: enc.encode_heartbeat(stream); break;
    }
    Bytes noise = random_bytes(rng, static_cast<std::size_t>(gap(rng)));
    for (auto& b : noise) {
      if (b < 20) b = b % 2 ? mv::kStxV1 : mv::kStxV2;  // plenty of false start markers
    }
    append(stream, noise);
  }
  const Decoded d = decode_whole(make(), stream);
  ASSERT_EQ(d.samples.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) EXPECT_EQ(d.samples[i].time_ns, written[i]);
  EXPECT_EQ(d.counters.samples, written.size());
  EXPECT_GT(d.counters.resyncs, 100u);
  expect_split_invariant(make(), std::span(stream).first(1500), 30);
}

TEST(proto_tlog, timestamps_and_frames) {
  MavlinkEncoder enc;
  Bytes stream;
  for (int i = 0; i < 3; ++i) {
    std::uint8_t ts[8];
    bytes::store_u64_be(ts, 1'700'000'000'000'000ULL + static_cast<std::uint64_t>(i) * 10'000);
    stream.insert(stream.end(), ts, ts + 8);
    if (i == 1) {
      enc.encode_heartbeat(stream);
    } else {
      enc.encode_scaled_imu(full_sample((i + 1) * 1'000'000), stream);
    }
  }
  Decoded d = decode_whole(make_tlog(), stream);
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.samples[0].time_ns, 1'000'000);  // device clock by default
  EXPECT_EQ(d.counters.frames, 3u);
  EXPECT_EQ(d.counters.unknown_messages, 1u);
  MavlinkOptions o;
  o.time_source = MavlinkOptions::TimeSource::kArrival;
  d = decode_whole(make_tlog(o), stream);
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.samples[1].time_ns, (1'700'000'000'000'000LL + 20'000) * 1000);
  expect_split_invariant(make_tlog(), stream);
  // Corruption in the middle: the next record is found again.
  Bytes bad = stream;
  bad[8 + 12] ^= 0xFF;
  d = decode_whole(make_tlog(), bad);
  EXPECT_EQ(d.samples.size(), 1u);
  EXPECT_EQ(d.counters.checksum_errors, 1u);
  expect_split_invariant(make_tlog(), bad);
}

// ---- who is on the link ---------------------------------------------------------------------

// An autopilot's IMU beside a companion computer whose ATTITUDE frames all arrive one byte
// short, with line noise between: the tally puts the failures on the companion and its message.
TEST(proto_mavlink, checksum_failures_are_counted_per_component_and_message) {
  MavlinkEncoderOptions autopilot;
  MavlinkEncoderOptions companion;
  companion.compid = 191;
  companion.truncate = false;
  MavlinkEncoder ap(autopilot), cc(companion);
  Bytes stream;
  std::mt19937 rng(3);
  for (int k = 0; k < 40; ++k) {
    ap.encode_highres_imu(full_sample(k * 5'000'000LL), stream);
    Bytes attitude;
    cc.encode_message(30, 39, Bytes(28, static_cast<std::uint8_t>(k)), attitude);
    attitude.erase(attitude.begin() + 20);  // the sender's bug: one payload byte missing
    stream.insert(stream.end(), attitude.begin(), attitude.end());
    if (k % 10 == 0)
      for (int i = 0; i < 30; ++i) stream.push_back(static_cast<std::uint8_t>(rng() % 0xF0));
  }
  ap.encode_highres_imu(full_sample(40 * 5'000'000LL), stream);  // the last short frame is checked too
  auto decoder = make()();
  FunctionSink sink([](const ImuSample&) {});
  decoder->feed(stream, 0, sink);
  decoder->finish(sink);
  const nlohmann::json tally = decoder->describe_sources();
  ASSERT_GE(tally.size(), 2u) << tally.dump();
  EXPECT_EQ(tally[0]["compid"], 1);
  EXPECT_EQ(tally[0]["frames"], 41);
  EXPECT_EQ(tally[0]["checksum_errors"], 0);
  const auto companion_row = std::find_if(tally.begin(), tally.end(), [](const nlohmann::json& r) {
    return r.value("compid", -1) == 191;
  });
  ASSERT_NE(companion_row, tally.end()) << tally.dump();
  EXPECT_EQ((*companion_row)["checksum_errors"], 40);
  EXPECT_EQ((*companion_row)["checksum_errors_by_message"]["30"], 40);
  // noise bytes below 0xF0 hold no start marker: every failure is the companion's
  EXPECT_EQ(decoder->counters().checksum_errors, 40u) << tally.dump();
}

// Noise with start markers makes checksum failures with made-up headers: they must not take the
// places of the real senders that come after it.
TEST(proto_mavlink, noise_does_not_crowd_real_components_out_of_the_tally) {
  std::mt19937 rng(8);
  Bytes stream;
  for (int i = 0; i < 20000; ++i) {
    const std::uint8_t b = static_cast<std::uint8_t>(rng());
    stream.push_back(i % 40 == 0 ? 0xFD : b);
  }
  MavlinkEncoderOptions late;
  late.compid = 42;
  MavlinkEncoder enc(late);
  for (int k = 0; k < 5; ++k) enc.encode_highres_imu(full_sample(k * 5'000'000LL), stream);
  auto decoder = make()();
  FunctionSink sink([](const ImuSample&) {});
  decoder->feed(stream, 0, sink);
  decoder->finish(sink);
  const nlohmann::json tally = decoder->describe_sources();
  ASSERT_FALSE(tally.empty());
  EXPECT_EQ(tally[0]["compid"], 42) << tally.dump();
  EXPECT_EQ(tally[0]["frames"], 5);
}

// ---- frames written by node-mavlink --------------------------------------------------------

// A real BlueROV2's telemetry log: its autopilot reports the IMU's temperature.
TEST(proto_tlog, a_real_log_carries_the_imu_temperature) {
  const std::string path = IMUCAL_SOURCE_DIR "/../shared/data/logs/ardusub_small.tlog";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  std::ifstream in(path, std::ios::binary);
  const Bytes log((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Decoded d = decode_whole(make_tlog(), log);
  std::size_t warm = 0;
  for (const ImuSample& s : d.samples) {
    if (!s.has_temperature()) continue;
    ++warm;
    // a vehicle's electronics in water: well inside what its sensors are rated for
    EXPECT_GT(s.temperature_degC, 0.0);
    EXPECT_LT(s.temperature_degC, 85.0);
  }
  EXPECT_GT(warm, 100u) << "of " << d.samples.size() << " samples";
}

TEST(proto_mavlink, decodes_stream_written_by_node_mavlink) {
  const std::filesystem::path out = std::filesystem::path(IMUCAL_BINARY_DIR) / "mavlink_vectors";
  const std::string script = std::string(IMUCAL_SOURCE_DIR) + "/tests/protocol/mavlink_vectors.js";
  const std::string cmd = "node '" + script + "' '" + out.string() + "' 11 800 2>/dev/null";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    GTEST_SKIP() << "node or the npm package node-mavlink is not available (" << cmd << ")";
  }
  std::ifstream bin(out / "stream.bin", std::ios::binary);
  const Bytes stream((std::istreambuf_iterator<char>(bin)), std::istreambuf_iterator<char>());
  std::ifstream js(out / "expected.json");
  const nlohmann::json expected = nlohmann::json::parse(js);
  ASSERT_GT(stream.size(), 1000u);

  for (int imu = 0; imu < 3; ++imu) {
    MavlinkOptions o;
    o.imu = imu;
    o.sysid = 1;
    const Decoded d = decode_whole(make(o), stream);
    std::vector<nlohmann::json> want;
    for (const auto& m : expected) {
      if (m["sysid"] != 1) continue;
      const int id = m["msgid"];
      const int instance = id == 26 ? 0 : id == 116 ? 1 : id == 129 ? 2 : m["id"].get<int>();
      if (instance != imu) continue;
      if (id == 105) {
        const int u = m["fields_updated"];
        if ((u & 7) != 7 && (u & 0x38) != 0x38 && (u & 0x1c0) != 0x1c0) continue;
      }
      want.push_back(m);
    }
    ASSERT_EQ(d.samples.size(), want.size()) << "imu " << imu;
    const char* axes[3] = {"x", "y", "z"};
    for (std::size_t i = 0; i < want.size(); ++i) {
      const auto& m = want[i];
      const ImuSample& s = d.samples[i];
      const int id = m["msgid"];
      if (id == 105) {
        EXPECT_EQ(s.time_ns, m["time_usec"].get<std::int64_t>() * 1000);
        for (int k = 0; k < 3; ++k) {
          if (s.has_accel()) {
            EXPECT_EQ(s.accel_mps2[k], m[std::string(axes[k]) + "acc"].get<double>()) << i;
          }
          if (s.has_gyro()) {
            EXPECT_EQ(s.gyro_radps[k], m[std::string(axes[k]) + "gyro"].get<double>()) << i;
          }
          if (s.has_mag()) {
            EXPECT_DOUBLE_EQ(s.mag_uT[k], 100.0 * m[std::string(axes[k]) + "mag"].get<double>()) << i;
          }
        }
      } else {
        const std::int64_t t = id == 27 ? m["time_usec"].get<std::int64_t>() * 1000
                                        : m["time_boot_ms"].get<std::int64_t>() * 1'000'000;
        EXPECT_EQ(s.time_ns, t) << i;
        for (int k = 0; k < 3; ++k) {
          EXPECT_DOUBLE_EQ(s.accel_mps2[k], m[std::string(axes[k]) + "acc"].get<int>() * mv::kMps2PerMilliG);
          EXPECT_DOUBLE_EQ(s.gyro_radps[k], m[std::string(axes[k]) + "gyro"].get<int>() * 1e-3);
          EXPECT_DOUBLE_EQ(s.mag_uT[k], m[std::string(axes[k]) + "mag"].get<int>() * 0.1);
        }
      }
    }
    EXPECT_EQ(d.counters.checksum_errors + d.counters.oversize > 0, true);
  }
  expect_split_invariant(make(), std::span(stream).first(2000), 20);
}

}  // namespace

}  // namespace imucal::protocol
