// WitMotion combined records: 28-byte 0x61 records (accel, gyro, angle, then the SD card's
// date and time), as the WT901SDCL-BT50 writes them (protocols/witmotion/README.md).
#include "example_stream.hpp"

#include <cmath>

#include "core/units.hpp"
#include "protocol/witmotion_options.hpp"
#include "protocol/witmotion_record_frame.hpp"

namespace imucal::examples {

namespace {

void put_counts(Bytes& out, double value, double full_scale) {
  const auto counts = static_cast<std::int16_t>(
      std::lround(value / full_scale * protocol::witmotion_record::kCountsPerFullScale));
  out.push_back(static_cast<std::uint8_t>(counts));
  out.push_back(static_cast<std::uint8_t>(static_cast<std::uint16_t>(counts) >> 8));
}

std::vector<ExampleStream> witmotion_record_examples(int samples) {
  const protocol::WitmotionOptions options;
  const double accel_full_scale_mps2 = options.accel_range_g * units::kStandardGravity_mps2;
  const double gyro_full_scale_radps = options.gyro_range_dps * units::kRadPerDeg;
  ExampleStream e;
  e.label = "WitmotionRecord";
  e.serial_reads = true;
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = example_sample(i);
    e.bytes.push_back(protocol::witmotion_record::kSync);
    e.bytes.push_back(protocol::witmotion_record::kFlagData);
    for (const double a : s.accel_mps2) put_counts(e.bytes, a, accel_full_scale_mps2);
    for (const double g : s.gyro_radps) put_counts(e.bytes, g, gyro_full_scale_radps);
    for (int angle = 0; angle < 3; ++angle) put_counts(e.bytes, 0, 180);
    // 2026-12-20 14:00:00 and 5 ms a record
    const int ms = 5 * i;
    const int seconds = ms / 1000;
    for (const int field : {26, 12, 20, 14 + seconds / 3600, seconds / 60 % 60, seconds % 60}) {
      e.bytes.push_back(static_cast<std::uint8_t>(field));
    }
    e.bytes.push_back(static_cast<std::uint8_t>(ms % 1000));
    e.bytes.push_back(static_cast<std::uint8_t>((ms % 1000) >> 8));
    e.expected.push_back(with_sensors(s, ImuSample::kAccel | ImuSample::kGyro));
  }
  e.tolerance.accel_mps2 = 0.5 * accel_full_scale_mps2 / 32768 + 1e-12;
  e.tolerance.gyro_radps = 0.5 * gyro_full_scale_radps / 32768 + 1e-12;
  return {e};
}

const ExampleRegistration kWitmotionRecordExample("witmotion_record", witmotion_record_examples);

}  // namespace

}  // namespace imucal::examples
