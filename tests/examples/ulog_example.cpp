// PX4 ULog: a file header, flag bits, the sensor_combined format of PX4 1.11 and one record a
// sample (gyro and accel as float32).
#include "example_stream.hpp"

#include "ulog_writer.hpp"

namespace imucal::examples {

namespace {

std::vector<ExampleStream> ulog_examples(int samples) {
  constexpr std::uint16_t kMsgId = 7;
  UlogWriter w;
  w.flag_bits(0);
  w.format(kUlogSensorCombinedFormat);
  w.add_logged(0, kMsgId, "sensor_combined");
  ExampleStream e;
  e.label = "Ulog";
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = example_sample(i);
    Bytes record;
    UlogWriter::put_u64(record, static_cast<std::uint64_t>(s.time_ns / 1000));
    for (const double g : s.gyro_radps) UlogWriter::put_f32(record, static_cast<float>(g));
    UlogWriter::put_u32(record, 5000);  // gyro_integral_dt
    UlogWriter::put_u32(record, 0);     // accelerometer_timestamp_relative
    for (const double a : s.accel_mps2) UlogWriter::put_f32(record, static_cast<float>(a));
    UlogWriter::put_u32(record, 5000);  // accelerometer_integral_dt
    record.push_back(0);                // accelerometer_clipping
    w.data(kMsgId, record);
    e.expected.push_back(with_sensors(s, ImuSample::kGyro | ImuSample::kAccel));
  }
  e.bytes = std::move(w.bytes());
  e.tolerance = float32_tolerance(0.5);
  return {e};
}

const ExampleRegistration kUlogExample("ulog", ulog_examples);

}  // namespace

}  // namespace imucal::examples
