// ArduPilot DataFlash decoder: a real log against an independent reader
// (tests/reference/dataflash_reference.py, written after ArduPilot's format description), and
// hand-built logs for units, instances and damage.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "dataflash_writer.hpp"
#include "decoder_test_util.hpp"
#include "imucal/core/error.hpp"
#include "protocol/dataflash_decoder.hpp"
#include "protocol/function_sink.hpp"
#include "reference_reader.hpp"

namespace {

using imucal::ImuSample;
using imucal::protocol::DataflashDecoder;
using imucal::protocol::DataflashOptions;
using namespace imucal::protocol::test;

const std::string kLogs = IMUCAL_SOURCE_DIR "/../shared/data/logs/";

MakeDecoder make_dataflash(DataflashOptions options = {}) {
  return [options] { return std::make_unique<DataflashDecoder>(options); };
}

// ---- a log written by hand (dataflash_writer.hpp) ------------------------------------------------

using imucal::examples::DataflashWriter;
constexpr std::uint8_t kImu = imucal::examples::kDataflashImu, kMag = imucal::examples::kDataflashMag;

DataflashWriter described_log(const std::string& gyro_unit_id = "E") {
  return imucal::examples::dataflash_described_log(gyro_unit_id);
}

void imu_record(DataflashWriter& w, std::uint64_t t_us, std::uint8_t instance, float g,
                std::uint8_t healthy = 1) {
  Bytes p;
  DataflashWriter::put<std::uint64_t>(p, t_us);
  p.push_back(instance);
  for (float v : {g, 2 * g, 3 * g, 0.5f, -0.25f, -9.75f}) DataflashWriter::put<float>(p, v);
  DataflashWriter::put<std::int16_t>(p, 4512);  // 45.12 degC, format c
  p.push_back(healthy);
  w.message(kImu, p);
}

void mag_record(DataflashWriter& w, std::uint64_t t_us, std::uint8_t instance) {
  Bytes p;
  DataflashWriter::put<std::uint64_t>(p, t_us);
  p.push_back(instance);
  for (const std::int16_t v : {std::int16_t{210}, std::int16_t{-35}, std::int16_t{420}})
    DataflashWriter::put<std::int16_t>(p, v);  // mGauss
  p.push_back(1);
  w.message(kMag, p);
}

DataflashWriter log_with_records(const std::string& gyro_unit_id = "E") {
  DataflashWriter w = described_log(gyro_unit_id);
  for (int k = 0; k < 10; ++k) {
    imu_record(w, 1'000'000 + 2500u * k, 0, 0.1f * static_cast<float>(k));
    imu_record(w, 1'000'000 + 2500u * k, 1, -0.1f * static_cast<float>(k));
    if (k % 4 == 0) mag_record(w, 1'000'100 + 2500u * k, 0);
  }
  return w;
}

TEST(proto_dataflash, scales_through_fmtu_unit_and_mult) {
  DataflashWriter w = log_with_records();
  const Decoded d = decode_whole(make_dataflash(), w.bytes());
  const std::vector<ImuSample>& s = d.samples;
  ASSERT_EQ(s.size(), 13u);
  EXPECT_EQ(s[0].time_ns, 1'000'000'000);
  EXPECT_EQ(s[0].present, ImuSample::kGyro | ImuSample::kAccel | ImuSample::kTemperature);
  EXPECT_DOUBLE_EQ(s[0].temperature_degC, 45.12);
  EXPECT_EQ(s[0].accel_mps2[2], static_cast<double>(-9.75f));
  const ImuSample& mag = s[1];
  ASSERT_EQ(mag.present, ImuSample::kMag);
  EXPECT_EQ(mag.time_ns, 1'000'100'000);
  EXPECT_NEAR(mag.mag_uT[0], 21.0, 1e-12);  // 210 mGauss
  EXPECT_NEAR(mag.mag_uT[2], 42.0, 1e-12);
  const float g9 = 0.1f * 9.0f;
  EXPECT_EQ(s.back().gyro_radps[2], static_cast<double>(3 * g9));
  EXPECT_EQ(d.counters.filtered, 10u);  // instance 1
  EXPECT_EQ(d.counters.malformed, 0u);
  expect_split_invariant(make_dataflash(), w.bytes(), 50);
}

TEST(proto_dataflash, deg_per_s_is_converted_and_an_unknown_unit_is_not_guessed) {
  DataflashWriter deg = log_with_records("k");
  const Decoded d = decode_whole(make_dataflash(), deg.bytes());
  ASSERT_FALSE(d.samples.empty());
  EXPECT_NEAR(d.samples.back().gyro_radps[0], 0.9 * M_PI / 180.0, 1e-7);

  DataflashWriter odd = log_with_records("s");  // gyro columns "in seconds"
  const Decoded o = decode_whole(make_dataflash(), odd.bytes());
  for (const ImuSample& s : o.samples) EXPECT_FALSE(s.has_gyro());
  EXPECT_EQ(o.counters.malformed, 10u);
}

TEST(proto_dataflash, selects_the_instance) {
  DataflashWriter w = log_with_records();
  DataflashOptions o;
  o.instance = 1;
  const Decoded d = decode_whole(make_dataflash(o), w.bytes());
  const auto gyro = std::count_if(d.samples.begin(), d.samples.end(),
                                  [](const ImuSample& s) { return s.has_gyro(); });
  EXPECT_EQ(gyro, 10);
  EXPECT_EQ(d.samples.back().gyro_radps[0], static_cast<double>(-0.1f * 9.0f));
  EXPECT_THROW(DataflashOptions::from_json({{"instance", 300}}), imucal::ConfigError);
  EXPECT_THROW(DataflashOptions::from_json({{"imu", 1}}), imucal::ConfigError);
}

// ---- the batch sampler: ISBH and ISBD, as LogStructure.h defines them ----------------------

constexpr std::uint8_t kIsbh = 190, kIsbd = 191;
constexpr std::uint16_t kGyroMul = 938;  // ArduPilot's INT16_MAX / radians(2000)

void isbh(DataflashWriter& w, std::uint16_t n, std::uint8_t sensor, std::uint8_t instance, std::uint16_t mul,
          std::uint16_t count, std::uint64_t sample_us, float rate_hz) {
  Bytes p;
  DataflashWriter::put<std::uint64_t>(p, sample_us + 500'000);  // written after the batch
  DataflashWriter::put<std::uint16_t>(p, n);
  p.push_back(sensor);
  p.push_back(instance);
  DataflashWriter::put<std::uint16_t>(p, mul);
  DataflashWriter::put<std::uint16_t>(p, count);
  DataflashWriter::put<std::uint64_t>(p, sample_us);
  DataflashWriter::put<float>(p, rate_hz);
  w.message(kIsbh, p);
}

// Samples 32·seqno .. 32·seqno+31 of axis a: raw value (a + 1)·(i − 40).
void isbd(DataflashWriter& w, std::uint16_t n, std::uint16_t seqno) {
  Bytes p;
  DataflashWriter::put<std::uint64_t>(p, 9'000'000);
  DataflashWriter::put<std::uint16_t>(p, n);
  DataflashWriter::put<std::uint16_t>(p, seqno);
  for (int axis = 0; axis < 3; ++axis)
    for (int k = 0; k < 32; ++k) DataflashWriter::put<std::int16_t>(p, static_cast<std::int16_t>((axis + 1) * (32 * seqno + k - 40)));
  w.message(kIsbd, p);
}

// The described log with ISBH/ISBD, a gyro batch of 64 samples at 1 kHz from 2 s on (IMU 0),
// then an accelerometer batch, and the 10 IMU records of instance 0 and 1 of log_with_records.
DataflashWriter batch_log() {
  DataflashWriter w = log_with_records();
  w.fmt(kIsbh, 3 + 8 + 2 + 1 + 1 + 2 + 2 + 8 + 4, "ISBH", "QHBBHHQf", "TimeUS,N,type,instance,mul,smp_cnt,SampleUS,smp_rate");
  w.fmt(kIsbd, 3 + 8 + 2 + 2 + 3 * 64, "ISBD", "QHHaaa", "TimeUS,N,seqno,x,y,z");
  isbh(w, 7, 1, 0, kGyroMul, 64, 2'000'000, 1000.0f);
  isbd(w, 7, 0);
  isbd(w, 7, 1);
  isbh(w, 8, 0, 0, 208, 32, 2'100'000, 1000.0f);  // accelerometer
  isbd(w, 8, 0);
  return w;
}

TEST(proto_dataflash, batch_sampler_gyro_at_the_sensor_rate_when_chosen) {
  DataflashWriter w = batch_log();
  // GIVEN no option: the batches are counted and listed, the IMU messages give the gyro
  const Decoded plain = decode_whole(make_dataflash(), w.bytes());
  EXPECT_EQ(plain.samples.size(), 13u);
  EXPECT_EQ(plain.counters.filtered, 10u + 3u);  // instance 1, and the three ISBD records
  DataflashDecoder lister;
  imucal::protocol::FunctionSink ignore([](const ImuSample&) {});
  lister.feed(w.bytes(), 0, ignore);
  lister.finish(ignore);
  const nlohmann::json sources = lister.describe_sources();
  bool gyro_row = false;
  for (const auto& row : sources) {
    if (row["message"] == "ISBD" && row["sensor"] == "gyro") {
      gyro_row = true;
      EXPECT_EQ(row["records"], 64);
      EXPECT_EQ(row["sample_rate_hz"], 1000.0);
      EXPECT_EQ(row["used"], false);
    }
  }
  EXPECT_TRUE(gyro_row) << sources.dump();

  // WHEN batch_sampler THEN the gyro is the batch's: sample i at SampleUS + i ms, raw / mul
  DataflashOptions o;
  o.batch_sampler = true;
  const Decoded d = decode_whole(make_dataflash(o), w.bytes());
  std::vector<ImuSample> gyro, accel;
  for (const ImuSample& s : d.samples) {
    if (s.has_gyro()) gyro.push_back(s);
    if (s.has_accel()) accel.push_back(s);
    EXPECT_FALSE(s.has_gyro() && s.has_accel());  // never from the same record
  }
  ASSERT_EQ(gyro.size(), 64u);
  for (std::size_t i = 0; i < gyro.size(); ++i) {
    EXPECT_EQ(gyro[i].time_ns, 2'000'000'000 + static_cast<std::int64_t>(i) * 1'000'000) << i;
    for (int a = 0; a < 3; ++a)
      EXPECT_DOUBLE_EQ(gyro[i].gyro_radps[a], (a + 1) * (static_cast<double>(i) - 40.0) / kGyroMul) << i;
  }
  EXPECT_EQ(accel.size(), 10u);  // the IMU messages' accelerometer, without their gyro
  EXPECT_EQ(d.counters.sequence_errors, 0u);
  expect_split_invariant(make_dataflash(o), w.bytes(), 50);
}

TEST(proto_dataflash, batch_records_without_their_header_or_out_of_order_are_counted) {
  DataflashWriter w = batch_log();
  isbd(w, 9, 0);  // batch 9 never had an ISBH: no samples
  isbh(w, 10, 1, 0, kGyroMul, 96, 3'000'000, 1000.0f);
  isbd(w, 10, 0);
  isbd(w, 10, 2);  // record 1 lost: record 2 keeps its place in time
  isbd(w, 10, 5);  // beyond the batch's 96 samples
  DataflashOptions o;
  o.batch_sampler = true;
  const Decoded d = decode_whole(make_dataflash(o), w.bytes());
  std::vector<ImuSample> gyro;
  for (const ImuSample& s : d.samples)
    if (s.has_gyro()) gyro.push_back(s);
  ASSERT_EQ(gyro.size(), 64u + 64u);
  EXPECT_EQ(gyro[64 + 32].time_ns, 3'000'000'000 + 64 * 1'000'000);  // sample 64 of batch 10
  EXPECT_EQ(d.counters.sequence_errors, 1u + 1u + 1u);  // no header, the gap, the one beyond
  EXPECT_EQ(d.counters.malformed, 1u);                  // beyond smp_cnt
}

TEST(proto_dataflash, a_damaged_record_makes_up_no_sample) {
  DataflashWriter w = log_with_records();
  Bytes& b = w.bytes();
  // Cut 7 bytes out of the middle of the third IMU record of instance 0: its length no longer
  // ends at the next start marker.
  std::size_t at = 0;
  int seen = 0;
  for (std::size_t i = 0; i + 11 < b.size(); ++i) {
    if (b[i] == 0xA3 && b[i + 1] == 0x95 && b[i + 2] == kImu && b[i + 11] == 0 && ++seen == 3) {
      at = i + 10;
      break;
    }
  }
  ASSERT_GT(at, 0u);
  b.erase(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + 7));
  const Decoded d = decode_whole(make_dataflash(), b);
  EXPECT_EQ(d.samples.size(), 12u);
  EXPECT_EQ(d.counters.resyncs, 1u);
  // A message type without FMT cannot be framed.
  DataflashWriter u = described_log();
  u.message(99, Bytes(20, 0x11));
  imu_record(u, 5, 0, 1.0f);
  const Decoded e = decode_whole(make_dataflash(), u.bytes());
  EXPECT_EQ(e.counters.unknown_messages, 1u);
  EXPECT_EQ(e.samples.size(), 1u);
}

TEST(proto_dataflash, foreign_bytes_give_no_samples) {
  std::mt19937 rng(11);
  Bytes noise(200000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  EXPECT_EQ(decode_whole(make_dataflash(), noise).samples.size(), 0u);
  const std::string ulg = kLogs + "px4_sample.ulg";
  if (std::filesystem::exists(ulg)) {
    EXPECT_EQ(decode_whole(make_dataflash(), read_bytes(ulg)).samples.size(), 0u);
  }
}

// ---- the real log, against the independent reader -------------------------------------------

TEST(proto_dataflash, every_imu_and_mag_record_of_a_real_log_matches_the_reference_reader) {
  const std::string path = kLogs + "ardusub_small.BIN";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  const auto imu = run_reference_records("dataflash_reference.py", "'" + path + "' --message IMU --instance 0");
  const auto mag = run_reference_records("dataflash_reference.py", "'" + path + "' --message MAG --instance 0");
  ASSERT_TRUE(imu && mag) << "tests/reference/dataflash_reference.py failed";
  const Decoded d = decode_whole(make_dataflash(), read_bytes(path));
  EXPECT_EQ(d.counters.malformed, 0u);
  EXPECT_EQ(d.counters.discarded_bytes, 0u);
  EXPECT_EQ(d.counters.unknown_messages, 0u);
  std::size_t i = 0, m = 0;
  for (const ImuSample& s : d.samples) {
    if (s.has_gyro()) {
      ASSERT_LT(i, imu->size());
      const nlohmann::json& r = (*imu)[i++];
      ASSERT_EQ(s.time_ns, r["TimeUS"].get<std::int64_t>() * 1000);
      EXPECT_EQ(s.gyro_radps[0], r["GyrX"].get<double>());
      EXPECT_EQ(s.gyro_radps[2], r["GyrZ"].get<double>());
      EXPECT_EQ(s.accel_mps2[1], r["AccY"].get<double>());
      EXPECT_EQ(s.temperature_degC, r["T"].get<double>());
    } else if (s.has_mag()) {
      ASSERT_LT(m, mag->size());
      const nlohmann::json& r = (*mag)[m++];
      ASSERT_EQ(s.time_ns, r["TimeUS"].get<std::int64_t>() * 1000);
      EXPECT_NEAR(s.mag_uT[0], r["MagX"].get<double>() * 0.1, 1e-9);  // mGauss
      EXPECT_NEAR(s.mag_uT[2], r["MagZ"].get<double>() * 0.1, 1e-9);
    }
    if (HasFailure()) return;
  }
  EXPECT_EQ(i, imu->size());
  EXPECT_EQ(m, mag->size());

  DataflashDecoder decoder;
  imucal::protocol::FunctionSink sink([](const ImuSample&) {});
  decoder.feed(read_bytes(path), 0, sink);
  decoder.finish(sink);
  int mags = 0;
  for (const nlohmann::json& s : decoder.describe_sources()) {
    if (s["message"] == "MAG") ++mags;
    EXPECT_EQ(s["used"].get<bool>(), s["instance"] == 0) << s.dump();
  }
  EXPECT_EQ(mags, 2);
}

}  // namespace
