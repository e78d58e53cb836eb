// PX4 ULog decoder: real logs against an independent reader (tests/reference/ulog_reference.py,
// written after the format specification), and hand-built files for what the real logs do not
// show (appended data, nested formats, a cut-off end, foreign bytes).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "decoder_test_util.hpp"
#include "ulog_writer.hpp"
#include "imucal/core/error.hpp"
#include "protocol/byte_order.hpp"
#include "protocol/ulog_decoder.hpp"
#include "reference_reader.hpp"

namespace {

using imucal::ImuSample;
using imucal::protocol::UlogDecoder;
using imucal::protocol::UlogOptions;
using namespace imucal::protocol::test;

const std::string kLogs = IMUCAL_SOURCE_DIR "/../shared/data/logs/";

MakeDecoder make_ulog(UlogOptions options = {}) {
  return [options] { return std::make_unique<UlogDecoder>(options); };
}

// ---- a ULog written by hand (ulog_writer.hpp) ------------------------------------------------

using imucal::examples::UlogWriter;
constexpr const char* kCombinedFormat = imucal::examples::kUlogSensorCombinedFormat;

Bytes combined_record(std::uint64_t t_us, float g, std::int32_t accel_relative) {
  Bytes b;
  UlogWriter::put_u64(b, t_us);
  for (int i = 0; i < 3; ++i) UlogWriter::put_f32(b, g * static_cast<float>(i + 1));
  UlogWriter::put_u32(b, 4000);
  UlogWriter::put_u32(b, static_cast<std::uint32_t>(accel_relative));
  for (int i = 0; i < 3; ++i) UlogWriter::put_f32(b, i == 2 ? -9.81f : 0.1f * g);
  UlogWriter::put_u32(b, 4000);
  b.push_back(0);
  return b;
}

// Definitions, a nested topic before the IMU one, info and an unknown message type between
// the records.
UlogWriter small_log() {
  UlogWriter w;
  w.flag_bits(0);
  w.format("vec3:float x;float y;float z;");
  w.format("wrapper:uint64_t timestamp;vec3[2] v;uint8_t[4] _padding0;");
  w.format(kCombinedFormat);
  w.add_logged(0, 3, "wrapper");
  w.add_logged(0, 7, "sensor_combined");
  for (int k = 0; k < 20; ++k) {
    w.data(7, combined_record(2'000'000 + 5000u * static_cast<unsigned>(k), 0.01f * static_cast<float>(k), 0));
    if (k == 5) w.message('I', Bytes{5, 'c', 'h', 'a', 'r', ' ', 'x'});
    if (k == 9) w.message('Z', Bytes(10, 0x42));  // a type the specification does not have
    if (k == 12) w.data(3, Bytes(8 + 24 + 4, 0));
  }
  return w;
}

TEST(proto_ulog, reads_records_through_their_format) {
  UlogWriter w = small_log();
  const Decoded d = decode_whole(make_ulog(), w.bytes());
  ASSERT_EQ(d.samples.size(), 20u);
  for (std::size_t k = 0; k < d.samples.size(); ++k) {
    const ImuSample& s = d.samples[k];
    EXPECT_EQ(s.time_ns, static_cast<std::int64_t>(2'000'000 + 5000 * k) * 1000);
    EXPECT_EQ(s.present, ImuSample::kGyro | ImuSample::kAccel);
    EXPECT_EQ(s.gyro_radps[1], static_cast<double>(0.01f * static_cast<float>(k) * 2.0f));
    EXPECT_EQ(s.accel_mps2[2], static_cast<double>(-9.81f));
  }
  EXPECT_EQ(d.counters.unknown_messages, 1u);
  EXPECT_EQ(d.counters.malformed, 0u);
  EXPECT_EQ(d.counters.discarded_bytes, 0u);
}

TEST(proto_ulog, any_split_gives_the_same_samples) {
  UlogWriter w = small_log();
  expect_split_invariant(make_ulog(), w.bytes(), 50);
}

TEST(proto_ulog, a_record_cut_off_at_an_appended_offset_is_dropped_and_reading_goes_on) {
  UlogWriter w;
  // The flag bits name the appended offset, which is only known once the file is laid out:
  // write it with a placeholder, then patch the offset in.
  w.flag_bits(1);
  const std::size_t offset_field = 16 + 3 + 16;
  w.format(kCombinedFormat);
  w.add_logged(0, 7, "sensor_combined");
  for (int k = 0; k < 5; ++k) w.data(7, combined_record(1'000'000 + 5000u * k, 0.5f, 0));
  // The logger died inside this record: only half of it reached the file.
  Bytes cut;
  UlogWriter::put_u16(cut, 2 + 45);
  cut.push_back('D');
  UlogWriter::put_u16(cut, 7);
  cut.resize(cut.size() + 20, 0xEE);
  w.bytes().insert(w.bytes().end(), cut.begin(), cut.end());
  const std::uint64_t appended = w.bytes().size();
  imucal::protocol::bytes::store_u64_le(w.bytes().data() + offset_field, appended);
  for (int k = 0; k < 3; ++k) w.data(7, combined_record(2'000'000 + 5000u * k, 0.25f, 0));

  const Decoded d = decode_whole(make_ulog(), w.bytes());
  ASSERT_EQ(d.samples.size(), 8u);
  EXPECT_EQ(d.samples[5].time_ns, 2'000'000'000LL);
  EXPECT_EQ(d.counters.discarded_bytes, cut.size());
  expect_split_invariant(make_ulog(), w.bytes(), 20);
}

TEST(proto_ulog, a_record_cut_off_by_the_end_of_the_file_is_dropped) {
  UlogWriter w = small_log();
  Bytes& b = w.bytes();
  b.resize(b.size() - 10);
  const Decoded d = decode_whole(make_ulog(), b);
  EXPECT_EQ(d.samples.size(), 19u);
  EXPECT_GT(d.counters.discarded_bytes, 0u);
}

TEST(proto_ulog, foreign_bytes_give_no_samples) {
  std::mt19937 rng(7);
  Bytes noise(200000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  EXPECT_EQ(decode_whole(make_ulog(), noise).samples.size(), 0u);
  // A real DataFlash log is no ULog either.
  const std::string bin = kLogs + "ardusub_small.BIN";
  if (std::filesystem::exists(bin)) {
    EXPECT_EQ(decode_whole(make_ulog(), read_bytes(bin)).samples.size(), 0u);
  }
}

TEST(proto_ulog, options_are_checked_by_name) {
  EXPECT_THROW(UlogOptions::from_json({{"instanse", 1}}), imucal::ConfigError);
  EXPECT_THROW(UlogOptions::from_json({{"source", "sensor_combined"}, {"device_id", 5}}),
               imucal::ConfigError);
  EXPECT_THROW(UlogOptions::from_json({{"device_id", -1}}), imucal::ConfigError);
  const UlogOptions o = UlogOptions::from_json({{"device_id", {2424842, "0x380022"}}});
  EXPECT_EQ(o.source, UlogOptions::Source::kSensors);
  ASSERT_EQ(o.device_ids.size(), 2u);
  EXPECT_EQ(o.device_ids[1], 0x380022u);
}

// ---- real logs, against the independent reader ----------------------------------------------

std::vector<ImuSample> with(const std::vector<ImuSample>& samples, std::uint8_t sensor) {
  std::vector<ImuSample> out;
  for (const ImuSample& s : samples)
    if ((s.present & sensor) != 0) out.push_back(s);
  return out;
}

void expect_vector(const imucal::Vec3d& got, const nlohmann::json& want, double scale,
                   const std::string& what) {
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(got[i], want[i].get<double>() * scale) << what << " axis " << i;
  }
}

class RealUlog : public ::testing::TestWithParam<const char*> {};

TEST_P(RealUlog, every_imu_record_matches_the_reference_reader) {
  const std::string path = kLogs + GetParam();
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  const auto records = run_reference_records("ulog_reference.py", "'" + path + "' --topic sensor_combined");
  ASSERT_TRUE(records) << "tests/reference/ulog_reference.py failed";
  const Decoded d = decode_whole(make_ulog(), read_bytes(path));
  EXPECT_EQ(d.counters.malformed, 0u);
  EXPECT_EQ(d.counters.discarded_bytes, 0u);

  const std::vector<ImuSample> gyro = with(d.samples, ImuSample::kGyro);
  ASSERT_EQ(gyro.size(), records->size());
  for (std::size_t k = 0; k < gyro.size(); ++k) {
    const nlohmann::json& r = (*records)[k];
    ASSERT_EQ(gyro[k].time_ns, r["timestamp"].get<std::int64_t>() * 1000) << "record " << k;
    expect_vector(gyro[k].gyro_radps, r["gyro_rad"], 1.0, "gyro " + std::to_string(k));
    ASSERT_NE(gyro[k].present & ImuSample::kAccel, 0) << "record " << k;  // relative time 0
    expect_vector(gyro[k].accel_mps2, r["accelerometer_m_s2"], 1.0, "accel " + std::to_string(k));
    if (HasFailure()) return;
  }
}

INSTANTIATE_TEST_SUITE_P(logs, RealUlog,
                         ::testing::Values("px4_sample.ulg", "px4_sample_log_small.ulg"));

// The older log keeps the magnetometer in sensor_combined, at its own time before the gyro's.
TEST(proto_ulog, the_magnetometer_of_an_older_log_comes_at_its_own_time) {
  const std::string path = kLogs + "px4_sample.ulg";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  const auto records = run_reference_records("ulog_reference.py", "'" + path + "' --topic sensor_combined");
  ASSERT_TRUE(records);
  std::vector<nlohmann::json> updates;  // one per distinct magnetometer time
  std::int64_t last = -1;
  for (const nlohmann::json& r : *records) {
    const std::int64_t t = r["timestamp"].get<std::int64_t>() +
                           r["magnetometer_timestamp_relative"].get<std::int64_t>();
    if (r["magnetometer_timestamp_relative"].get<std::int64_t>() == 0x7FFFFFFF || t == last) continue;
    last = t;
    nlohmann::json u = r;
    u["time_us"] = t;
    updates.push_back(u);
  }
  const std::vector<ImuSample> mag = with(decode_whole(make_ulog(), read_bytes(path)).samples,
                                          ImuSample::kMag);
  ASSERT_EQ(mag.size(), updates.size());
  for (std::size_t k = 0; k < mag.size(); ++k) {
    ASSERT_EQ(mag[k].time_ns, updates[k]["time_us"].get<std::int64_t>() * 1000) << k;
    expect_vector(mag[k].mag_uT, updates[k]["magnetometer_ga"], 100.0, "mag " + std::to_string(k));
    if (HasFailure()) return;
  }
}

// The newer log: vehicle_magnetometer beside sensor_combined; per-sensor topics at 1 Hz, three
// gyros and accelerometers told apart by device_id.
TEST(proto_ulog, lists_instances_and_selects_them_by_instance_or_device_id) {
  const std::string path = kLogs + "px4_sample_log_small.ulg";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  const auto summary = run_reference_reader("ulog_reference.py", "'" + path + "'");
  ASSERT_TRUE(summary);
  const auto topic = [&](const std::string& name, int multi_id) {
    for (const nlohmann::json& t : (*summary)["topics"])
      if (t["name"] == name && t["multi_id"] == multi_id) return t;
    return nlohmann::json();
  };

  const Bytes log = read_bytes(path);
  UlogDecoder decoder;
  std::vector<ImuSample> samples;
  imucal::protocol::FunctionSink sink([&](const ImuSample& s) { samples.push_back(s); });
  decoder.feed(log, 0, sink);
  decoder.finish(sink);
  const nlohmann::json sources = decoder.describe_sources();
  int gyro_instances = 0;
  for (const nlohmann::json& s : sources) {
    const nlohmann::json want = topic(s["topic"], s["instance"]);
    if (want.is_null()) {  // the reader lists topics with records only
      EXPECT_EQ(s["records"], 0) << s.dump();
      continue;
    }
    EXPECT_EQ(s["records"], want["count"]) << s.dump();
    if (want.contains("device_id") && want["count"].get<int>() > 0) {
      EXPECT_EQ(s["device_id"], want["device_id"]) << s.dump();
    }
    if (s["topic"] == "sensor_gyro") ++gyro_instances;
    const bool used = !s["used"].empty();
    EXPECT_EQ(used, s["topic"] == "sensor_combined" ||
                        (s["topic"] == "vehicle_magnetometer" && s["instance"] == 0))
        << s.dump();
  }
  EXPECT_EQ(gyro_instances, 3);
  const nlohmann::json vmag = topic("vehicle_magnetometer", 0);
  EXPECT_EQ(with(samples, ImuSample::kMag).size(), vmag["count"].get<std::size_t>());

  // The second gyro and accelerometer, by instance and by device_id: the same records.
  UlogOptions by_instance;
  by_instance.source = UlogOptions::Source::kSensors;
  by_instance.instance = 1;
  const Decoded a = decode_whole(make_ulog(by_instance), log);
  const nlohmann::json gyro1 = topic("sensor_gyro", 1);
  ASSERT_EQ(with(a.samples, ImuSample::kGyro).size(), gyro1["count"].get<std::size_t>());
  const ImuSample first = with(a.samples, ImuSample::kGyro).front();
  EXPECT_EQ(first.time_ns, gyro1["first"]["timestamp_sample"].get<std::int64_t>() * 1000);
  EXPECT_EQ(first.gyro_radps[2], gyro1["first"]["z"].get<double>());
  ASSERT_TRUE(first.has_temperature());
  EXPECT_EQ(first.temperature_degC, gyro1["first"]["temperature"].get<double>());

  UlogOptions by_device;
  by_device.device_ids = {gyro1["device_id"].get<std::uint32_t>()};
  by_device.source = UlogOptions::Source::kSensors;
  const Decoded b = decode_whole(make_ulog(by_device), log);
  expect_same(Decoded{with(a.samples, ImuSample::kGyro | ImuSample::kAccel), {}},
              Decoded{with(b.samples, ImuSample::kGyro | ImuSample::kAccel), {}}, "by device_id");
}

// Definitions a hostile or damaged file may hold: counts that would wrap a size, an IMU topic
// without its accelerometer, incompatibility bits the specification does not know.
TEST(proto_ulog, definitions_that_cannot_be_laid_out_give_no_made_up_values) {
  UlogWriter huge;
  huge.flag_bits(0);
  huge.format("sensor_combined:float[3] gyro_rad;uint64_t[2305843009213693952] timestamp;");
  huge.add_logged(0, 7, "sensor_combined");
  for (int k = 0; k < 5; ++k) huge.data(7, combined_record(1'000'000 + 5000u * k, 0.5f, 0));
  const Decoded h = decode_whole(make_ulog(), huge.bytes());
  EXPECT_TRUE(h.samples.empty());
  EXPECT_EQ(h.counters.malformed, 1u);  // the subscription whose format cannot be laid out

  UlogWriter gyro_only;
  gyro_only.flag_bits(0);
  gyro_only.format("sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;");
  gyro_only.add_logged(0, 7, "sensor_combined");
  for (int k = 0; k < 5; ++k) {
    Bytes b;
    UlogWriter::put_u64(b, 1'000'000 + 5000u * static_cast<unsigned>(k));
    for (int i = 0; i < 3; ++i) UlogWriter::put_f32(b, 0.25f);
    UlogWriter::put_u32(b, 5000);
    gyro_only.data(7, b);
  }
  const Decoded g = decode_whole(make_ulog(), gyro_only.bytes());
  ASSERT_EQ(g.samples.size(), 5u);
  for (const ImuSample& s : g.samples) EXPECT_EQ(s.present, ImuSample::kGyro);

  UlogWriter future;
  Bytes flags(40, 0);
  flags[8 + 3] = 0x04;  // an incompatibility bit of a later version of the format
  future.message('B', flags);
  future.format(kCombinedFormat);
  future.add_logged(0, 7, "sensor_combined");
  future.data(7, combined_record(1'000'000, 0.5f, 0));
  const Decoded f = decode_whole(make_ulog(), future.bytes());
  EXPECT_TRUE(f.samples.empty());
  EXPECT_EQ(f.counters.unknown_messages, 3u);
}

// A sensor whose value is not finite is left out, values and all; the others of the record stay.
TEST(proto_ulog, a_value_that_is_not_finite_drops_its_sensor_only) {
  UlogWriter w;
  w.flag_bits(0);
  w.format(kCombinedFormat);
  w.add_logged(0, 7, "sensor_combined");
  Bytes record = combined_record(1'000'000, 0.5f, 0);
  const float not_a_number = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(record.data() + 8 + 4, &not_a_number, 4);  // gyro_rad[1]
  w.data(7, record);
  const Decoded d = decode_whole(make_ulog(), w.bytes());
  ASSERT_EQ(d.samples.size(), 1u);
  EXPECT_EQ(d.samples[0].present, ImuSample::kAccel);
  EXPECT_EQ(d.samples[0].gyro_radps, (imucal::Vec3d{0.0, 0.0, 0.0}));
  EXPECT_EQ(d.counters.malformed, 1u);
}

}  // namespace
