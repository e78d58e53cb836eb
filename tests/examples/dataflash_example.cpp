// ArduPilot DataFlash (.bin): the description as ArduPilot 4.x writes it (FMT, UNIT, MULT,
// FMTU), then an IMU record a sample (float32 rad/s and m/s/s) and a MAG record (int16 mGauss).
#include "example_stream.hpp"

#include <cmath>

#include "dataflash_writer.hpp"

namespace imucal::examples {

namespace {

std::vector<ExampleStream> dataflash_examples(int samples) {
  DataflashWriter w = dataflash_described_log();
  ExampleStream e;
  e.label = "Dataflash";
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = example_sample(i);
    const auto time_us = static_cast<std::uint64_t>(s.time_ns / 1000);
    Bytes imu;
    DataflashWriter::put<std::uint64_t>(imu, time_us);
    imu.push_back(0);  // instance
    for (const double g : s.gyro_radps) DataflashWriter::put<float>(imu, static_cast<float>(g));
    for (const double a : s.accel_mps2) DataflashWriter::put<float>(imu, static_cast<float>(a));
    DataflashWriter::put<std::int16_t>(imu, 4125);  // 41.25 degC, format c
    imu.push_back(1);                               // healthy
    w.message(kDataflashImu, imu);
    Bytes mag;
    DataflashWriter::put<std::uint64_t>(mag, time_us);
    mag.push_back(0);
    for (const double m : s.mag_uT) {
      DataflashWriter::put<std::int16_t>(mag, static_cast<std::int16_t>(std::lround(m * 10)));
    }
    mag.push_back(1);
    w.message(kDataflashMag, mag);
    e.expected.push_back(with_sensors(s, ImuSample::kGyro | ImuSample::kAccel));
    e.expected.push_back(with_sensors(s, ImuSample::kMag));
  }
  e.bytes = std::move(w.bytes());
  e.tolerance = float32_tolerance(0.5);
  e.tolerance.mag_uT = 0.05 + 1e-9;  // 0.1 uT steps
  return {e};
}

const ExampleRegistration kDataflashExample("dataflash", dataflash_examples);

}  // namespace

}  // namespace imucal::examples
