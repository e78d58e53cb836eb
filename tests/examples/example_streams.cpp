#include "example_stream.hpp"

#include <cmath>
#include <utility>

namespace imucal::examples {

namespace {

std::vector<std::pair<std::string, ExampleMaker>>& example_makers() {
  static std::vector<std::pair<std::string, ExampleMaker>> makers;
  return makers;
}

}  // namespace

ExampleRegistration::ExampleRegistration(std::string_view protocol, ExampleMaker make) {
  example_makers().emplace_back(std::string(protocol), make);
}

std::vector<ExampleStream> example_streams(std::string_view protocol, int samples) {
  for (const auto& [name, make] : example_makers()) {
    if (name == protocol) return make(samples);
  }
  return {};
}

ImuSample example_sample(int i) {
  const double t = 0.005 * i;
  ImuSample s;
  s.time_ns = 1'000'000'000LL + static_cast<std::int64_t>(i) * 5'000'000LL;
  s.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
  s.gyro_radps = {2.0 * std::sin(3.1 * t), -1.5 * std::cos(1.7 * t), 0.4 * std::sin(7.3 * t + 1)};
  s.accel_mps2 = {9.0 * std::sin(0.9 * t), -6.0 * std::cos(1.3 * t), 9.8 + 3.0 * std::sin(5.1 * t)};
  s.mag_uT = {21.0 + 30.0 * std::sin(0.7 * t), -3.0 + 40.0 * std::cos(0.4 * t), 42.0 * std::cos(0.2 * t)};
  return s;
}

ExampleTolerance float32_tolerance(double ulps) {
  ExampleTolerance tol;
  tol.gyro_radps = ulps * 2.5 * 0x1.0p-23;
  tol.accel_mps2 = ulps * 16.0 * 0x1.0p-23;
  return tol;
}

ImuSample with_sensors(ImuSample sample, std::uint8_t present) {
  sample.present = present;
  return sample;
}

}  // namespace imucal::examples
