// HID report layouts: the shipped DualSense and DualShock 4 USB layouts, their calibration
// feature reports, timestamp unwrapping, and report-level errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "decoder_test_util.hpp"
#include "imucal/core/error.hpp"
#include "protocol/byte_order.hpp"
#include "protocol/hid_decoder.hpp"
#include "protocol/hid_encoder.hpp"
#include "protocol/protocol_descriptor.hpp"
#include "core/units.hpp"

namespace imucal::protocol {
namespace {

using namespace test;

struct Collect {
  std::vector<ImuSample> samples;
  FunctionSink<std::function<void(const ImuSample&)>> sink{[this](const ImuSample& s) { samples.push_back(s); }};
};

Bytes dualsense_report(std::int16_t gx, std::int16_t gy, std::int16_t gz, std::int16_t ax,
                       std::int16_t ay, std::int16_t az, std::uint32_t ticks) {
  Bytes r(64, 0);
  r[0] = 0x01;
  const std::int16_t v[6] = {gx, gy, gz, ax, ay, az};
  for (int i = 0; i < 6; ++i) bytes::store_u16_le(&r[16 + 2 * i], static_cast<std::uint16_t>(v[i]));
  bytes::store_u32_le(&r[28], ticks);
  return r;
}

TEST(proto_hid_layout, shipped_layouts) {
  const HidLayout ds = HidLayout::load("dualsense");
  EXPECT_EQ(ds.report_id, std::uint8_t{1});
  EXPECT_EQ(ds.min_length, 64u);
  EXPECT_EQ(ds.vid, 0x054C);
  EXPECT_EQ(ds.sensors[0].axes[0].field.offset, 16);
  EXPECT_EQ(ds.sensors[1].axes[2].field.offset, 26);
  EXPECT_EQ(ds.timestamp.field.offset, 28);
  EXPECT_EQ(ds.timestamp.tick_ns_num, 1000);
  EXPECT_EQ(ds.timestamp.tick_ns_den, 3);
  EXPECT_EQ(ds.present_bits(), ImuSample::kGyro | ImuSample::kAccel);
  EXPECT_EQ(ds.calibration.feature_report_id, 5);
  const HidLayout ds4 = HidLayout::load("ds4");
  EXPECT_EQ(ds4.sensors[0].axes[0].field.offset, 13);
  EXPECT_EQ(ds4.sensors[1].axes[0].field.offset, 19);
  EXPECT_EQ(ds4.timestamp.field.offset, 10);
  EXPECT_EQ(ds4.timestamp.field.type, HidLayout::FieldType::kU16);
  EXPECT_EQ(ds4.calibration.feature_report_id, 2);
}

TEST(proto_hid_decoder, dualsense_nominal_scale_and_timestamp) {
  HidDecoder d(HidLayout::load("dualsense"));
  Collect c;
  // Resting flat: 8192 counts of +1 g on y; 16 counts of gyro = 1 deg/s nominal.
  d.feed(dualsense_report(16, -32, 0, 0, 8192, 0, 3000), 111, c.sink);
  d.feed(dualsense_report(0, 0, 0, 0, 8192, 0, 3000 + 3 * 4000), 222, c.sink);  // +4 ms
  ASSERT_EQ(c.samples.size(), 2u);
  const ImuSample& s = c.samples[0];
  EXPECT_EQ(s.present, ImuSample::kGyro | ImuSample::kAccel);
  EXPECT_NEAR(units::rad_to_deg(s.gyro_radps[0]), 16 * 2048.0 / 32767.0, 1e-12);
  EXPECT_NEAR(units::rad_to_deg(s.gyro_radps[1]), -32 * 2048.0 / 32767.0, 1e-12);
  EXPECT_NEAR(s.accel_mps2[1], units::kStandardGravity_mps2, 4e-4 * units::kStandardGravity_mps2);
  EXPECT_EQ(s.time_ns, 1'000'000);  // 3000 ticks of 1/3 us
  EXPECT_EQ(c.samples[1].time_ns - s.time_ns, 4'000'000);
  EXPECT_EQ(d.counters().frames, 2u);
}

TEST(proto_hid_decoder, calibration_feature_report) {
  // A DualSense calibration report (values as read from a real controller's 0x05 report).
  Bytes f(41, 0);
  f[0] = 0x05;
  const std::int16_t v[17] = {-7, 9, -7,                                // gyro bias p, y, r
                              8958, -8972, 8891, -8871, 8841, -8856,    // +/- per axis
                              540, 540,                                 // speed plus, minus
                              8403, -8441, 8383, -8022, 7868, -8726};   // acc +/- x, y, z
  for (int i = 0; i < 17; ++i) bytes::store_u16_le(&f[1 + 2 * i], static_cast<std::uint16_t>(v[i]));
  HidDecoder d(HidLayout::load("dualsense"));
  ASSERT_TRUE(d.apply_feature_report(f));
  EXPECT_TRUE(d.calibrated());
  Collect c;
  d.feed(dualsense_report(1000, 0, 0, 8403, 8383, 7868, 0), 0, c.sink);
  ASSERT_EQ(c.samples.size(), 1u);
  // gyro deg/s = raw * 1080 / (|8958+7| + |-8972+7|) ; accel g = (raw - bias) * 2 / range.
  EXPECT_NEAR(units::rad_to_deg(c.samples[0].gyro_radps[0]), 1000.0 * 1080.0 / (8965 + 8965), 1e-9);
  const double bias_x = 8403 - (8403 + 8441) / 2;  // integer halving, as the driver does
  EXPECT_NEAR(c.samples[0].accel_mps2[0], (8403 - bias_x) * 2.0 / 16844 * units::kStandardGravity_mps2, 1e-9);
  EXPECT_NEAR(c.samples[0].accel_mps2[0], units::kStandardGravity_mps2, 1e-3);
  // Wrong id or length: refused, nominal scale kept.
  HidDecoder d2(HidLayout::load("dualsense"));
  Bytes wrong = f;
  wrong[0] = 0x02;
  EXPECT_FALSE(d2.apply_feature_report(wrong));
  EXPECT_FALSE(d2.apply_feature_report(std::span(f).first(20)));
  // Through the factory, as a capture header would pass it.
  std::string hex;
  for (auto b : f) {
    char buf[4];
    std::snprintf(buf, sizeof buf, "%02x", b);
    hex += buf;
  }
  auto d3 = make_decoder("hid", {{"layout", "dualsense"}, {"feature_report", hex}});
  EXPECT_TRUE(dynamic_cast<HidDecoder&>(*d3).calibrated());
  EXPECT_THROW(make_decoder("hid", {{"layout", "dualsense"}, {"feature_report", "0501"}}), ConfigError);
}

TEST(proto_hid_decoder, ds4_timestamp_wraps_and_is_unwrapped) {
  const HidLayout layout = HidLayout::load("ds4");
  HidEncoder enc(layout);
  HidDecoder d(layout);
  Collect c;
  ImuSample s;
  s.present = ImuSample::kGyro | ImuSample::kAccel;
  s.accel_mps2 = {0, 9.80665, 0};
  // 4 ms reports for 2 s: the 16-bit counter of 16/3 us ticks wraps every 349.5 ms.
  const std::int64_t period_ns = 4'000'000;
  for (int i = 0; i < 500; ++i) {
    const std::int64_t t = 3'000'000'000LL + i * period_ns;
    d.feed(enc.encode(s, t), t, c.sink);
  }
  // Then a 1.2 s gap (more than three wraps): recovered from the arrival clock.
  const std::int64_t t_gap = 3'000'000'000LL + 499 * period_ns + 1'200'000'000LL;
  d.feed(enc.encode(s, t_gap), t_gap, c.sink);
  ASSERT_EQ(c.samples.size(), 501u);
  for (int i = 1; i < 500; ++i) {
    // One tick is 5.33 us: a 4 ms step is 750 ticks exactly.
    EXPECT_EQ(c.samples[static_cast<std::size_t>(i)].time_ns - c.samples[static_cast<std::size_t>(i - 1)].time_ns, period_ns) << i;
  }
  EXPECT_NEAR(static_cast<double>(c.samples[500].time_ns - c.samples[499].time_ns), 1.2e9, 6e3);
}

TEST(proto_hid_decoder, report_errors_are_counted) {
  HidDecoder d(HidLayout::load("dualsense"));
  Collect c;
  Bytes other = dualsense_report(0, 0, 0, 0, 0, 0, 0);
  other[0] = 0x31;  // the Bluetooth report id: not this layout
  d.feed(other, 0, c.sink);
  const Bytes full = dualsense_report(0, 0, 0, 0, 0, 0, 0);
  d.feed(std::span(full).first(30), 0, c.sink);
  d.feed(Bytes{}, 0, c.sink);
  d.feed(Bytes(5000, 1), 0, c.sink);
  EXPECT_TRUE(c.samples.empty());
  EXPECT_EQ(d.counters().unknown_messages, 2u);
  EXPECT_EQ(d.counters().malformed, 1u);
  EXPECT_EQ(d.counters().oversize, 1u);
  EXPECT_EQ(d.counters().frames, 0u);
}

TEST(proto_hid_layout, user_layout_with_axis_mapping_sign_and_big_endian) {
  const nlohmann::json j = {
      {"name", "custom"},
      {"gyro", {{"type", "s16"}, {"byte_order", "big_endian"}, {"unit", "rad/s"}, {"scale", 0.001},
                {"x", {{"offset", 4}}}, {"y", {{"offset", 0}, {"sign", -1}}}, {"z", {{"offset", 2}}}}},
      {"mag", {{"type", "s32"}, {"unit", "nT"}, {"scale", 1}, {"x", {{"offset", 6}}}, {"y", {{"offset", 10}}},
               {"z", {{"offset", 14}}}}}};
  const HidLayout layout = HidLayout::from_json(j, "custom.json");
  EXPECT_FALSE(layout.report_id.has_value());
  EXPECT_EQ(layout.min_length, 18u);
  HidDecoder d(layout);
  Collect c;
  Bytes r(18, 0);
  bytes::store_u16_be(&r[0], 100);
  bytes::store_u16_be(&r[2], static_cast<std::uint16_t>(-200));
  bytes::store_u16_be(&r[4], 300);
  bytes::store_u32_le(&r[6], 50000);
  d.feed(r, 77, c.sink);
  ASSERT_EQ(c.samples.size(), 1u);
  EXPECT_DOUBLE_EQ(c.samples[0].gyro_radps[0], 0.3);
  EXPECT_DOUBLE_EQ(c.samples[0].gyro_radps[1], -0.1);
  EXPECT_DOUBLE_EQ(c.samples[0].gyro_radps[2], -0.2);
  EXPECT_DOUBLE_EQ(c.samples[0].mag_uT[0], 50.0);
  EXPECT_EQ(c.samples[0].time_ns, 77);  // no timestamp field: arrival time
  EXPECT_EQ(c.samples[0].present, ImuSample::kGyro | ImuSample::kMag);
  // Encoder round trip through the same layout.
  ImuSample s = c.samples[0];
  const Bytes back = HidEncoder(layout).encode(s, 0);
  EXPECT_EQ(back, r);

  nlohmann::json bad = j;
  bad["gyro"].erase("z");
  EXPECT_THROW(HidLayout::from_json(bad, "x"), ConfigError);
  bad = j;
  bad["gyro"]["unit"] = "rpm";
  EXPECT_THROW(HidLayout::from_json(bad, "x"), ConfigError);
  bad = j;
  bad["timestamp"] = {{"offset", 0}, {"type", "s16"}, {"tick_ns", 1}};
  EXPECT_THROW(HidLayout::from_json(bad, "x"), ConfigError);
  bad = j;
  bad["timestamp"] = {{"offset", 0}, {"tick_ns", "1/0"}};
  EXPECT_THROW(HidLayout::from_json(bad, "x"), ConfigError);
}

TEST(proto_hid_encoder, dualsense_round_trip) {
  const HidLayout layout = HidLayout::load("dualsense");
  HidEncoder enc(layout);
  HidDecoder d(layout);
  Collect c;
  std::mt19937 rng(1);
  std::normal_distribution<double> rate(0, 3), acc(0, 10);
  std::vector<ImuSample> written;
  for (int i = 0; i < 100; ++i) {
    ImuSample s;
    s.present = ImuSample::kGyro | ImuSample::kAccel;
    s.gyro_radps = {rate(rng), rate(rng), rate(rng)};
    s.accel_mps2 = {acc(rng), acc(rng), acc(rng)};
    d.feed(enc.encode(s, 1'000'000LL * i), 0, c.sink);
    written.push_back(s);
  }
  ASSERT_EQ(c.samples.size(), 100u);
  const double gyro_lsb = units::deg_to_rad(2048.0 / 32767.0), acc_lsb = 4.0 / 32767.0 * units::kStandardGravity_mps2;
  for (std::size_t i = 0; i < 100; ++i) {
    EXPECT_EQ(c.samples[i].time_ns, static_cast<std::int64_t>(i) * 1'000'000);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(c.samples[i].gyro_radps[a], written[i].gyro_radps[a], gyro_lsb / 2 + 1e-12);
      if (std::abs(written[i].accel_mps2[a]) < 39) {
        EXPECT_NEAR(c.samples[i].accel_mps2[a], written[i].accel_mps2[a], acc_lsb / 2 + 1e-12);
      }
    }
  }
}

}  // namespace
}  // namespace imucal::protocol
