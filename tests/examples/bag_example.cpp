#include "bag_example.hpp"

#include <utility>

#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>

#include "core/units.hpp"

namespace imucal::examples {

std::vector<double> ros_imu_doubles(const ImuSample& s) {
  std::vector<double> d = {0, 0, 0, 1, -1, 0, 0, 0, 0, 0, 0, 0, 0};
  d.insert(d.end(), s.gyro_radps.begin(), s.gyro_radps.end());
  d.resize(d.size() + 9, 0.0);
  d.insert(d.end(), s.accel_mps2.begin(), s.accel_mps2.end());
  d.resize(d.size() + 9, 0.0);
  return d;
}

std::vector<double> ros_magnetic_field_doubles(const ImuSample& s) {
  std::vector<double> d;
  for (const double m : s.mag_uT) d.push_back(m / units::kMicroteslaPerTesla);
  d.resize(d.size() + 9, 0.0);
  return d;
}

Bytes compressed(const Bytes& data, const std::string& compression) {
  Bytes packed;
  if (compression == "zstd") {
    packed.resize(ZSTD_compressBound(data.size()));
    packed.resize(ZSTD_compress(packed.data(), packed.size(), data.data(), data.size(), 3));
  } else if (compression == "lz4") {
    packed.resize(LZ4F_compressFrameBound(data.size(), nullptr));
    packed.resize(LZ4F_compressFrame(packed.data(), packed.size(), data.data(), data.size(), nullptr));
  } else if (compression == "bz2") {
    auto length = static_cast<unsigned int>(data.size() + data.size() / 100 + 600);
    packed.resize(length);
    Bytes source = data;
    BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(packed.data()), &length,
                             reinterpret_cast<char*>(source.data()), static_cast<unsigned int>(source.size()), 9,
                             0, 0);
    packed.resize(length);
  } else {
    packed = data;
  }
  return packed;
}

ExampleStream bag_example(const char* label, Bytes bag, int samples) {
  ExampleStream e;
  e.label = label;
  e.bytes = std::move(bag);
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = example_sample(i);
    e.expected.push_back(with_sensors(s, ImuSample::kGyro | ImuSample::kAccel));
    e.expected.push_back(with_sensors(s, ImuSample::kMag));
  }
  e.tolerance.mag_uT = 1e-9;
  return e;
}

}  // namespace imucal::examples
