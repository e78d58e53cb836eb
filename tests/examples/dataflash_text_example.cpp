// ArduPilot DataFlash as text (.log): FMT lines, then an IMU line a sample (floats printed
// with %.9g) and a MAG line (integer mGauss) every fourth.
#include "example_stream.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace imucal::examples {

namespace {

std::vector<ExampleStream> dataflash_text_examples(int samples) {
  std::string text =
      "FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\n"
      "FMT, 162, 40, IMU, QBffffffcB, TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,T,GH\n"
      "FMT, 117, 19, MAG, QBhhhB, TimeUS,I,MagX,MagY,MagZ,Health\n";
  ExampleStream e;
  e.label = "DataflashText";
  char line[256];
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = example_sample(i);
    const auto time_us = static_cast<long long>(s.time_ns / 1000);
    std::snprintf(line, sizeof line, "IMU, %lld, 0, %.9g, %.9g, %.9g, %.9g, %.9g, %.9g, 41.25, 1\n", time_us,
                  s.gyro_radps[0], s.gyro_radps[1], s.gyro_radps[2], s.accel_mps2[0], s.accel_mps2[1],
                  s.accel_mps2[2]);
    text += line;
    e.expected.push_back(with_sensors(s, ImuSample::kGyro | ImuSample::kAccel));
    if (i % 4 == 0) {
      std::snprintf(line, sizeof line, "MAG, %lld, 0, %ld, %ld, %ld, 1\n", time_us, std::lround(s.mag_uT[0] * 10),
                    std::lround(s.mag_uT[1] * 10), std::lround(s.mag_uT[2] * 10));
      text += line;
      e.expected.push_back(with_sensors(s, ImuSample::kMag));
    }
  }
  e.bytes = text_bytes(text);
  e.tolerance = float32_tolerance(1);  // the decoder reads the printed floats as float32
  e.tolerance.mag_uT = 0.05 + 1e-9;    // 0.1 uT steps
  return {e};
}

const ExampleRegistration kDataflashTextExample("dataflash_text", dataflash_text_examples);

}  // namespace

}  // namespace imucal::examples
