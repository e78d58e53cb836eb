#include "skeleton_example.hpp"

#include <cmath>

#include "skeleton_decoder.hpp"

namespace imucal::examples {

Bytes skeleton_frame(const std::int16_t (&counts)[6]) {
  Bytes f = {protocol::SkeletonDecoder::kSync, static_cast<std::uint8_t>(protocol::SkeletonDecoder::kFrameBytes)};
  for (const std::int16_t v : counts) {
    f.push_back(static_cast<std::uint8_t>(v & 0xFF));
    f.push_back(static_cast<std::uint8_t>((v >> 8) & 0xFF));
  }
  f.push_back(0);
  f.push_back(protocol::skeleton_checksum(f.data()));
  return f;
}

namespace {

// One frame a sample, its values rounded to counts; a protocol with an encoder uses that.
std::vector<ExampleStream> skeleton_examples(int samples) {
  using protocol::SkeletonDecoder;
  ExampleStream e;
  e.label = "Skeleton";
  e.serial_reads = true;
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = example_sample(i);
    std::int16_t counts[6];
    for (std::size_t k = 0; k < 3; ++k) {
      counts[k] = static_cast<std::int16_t>(std::lround(s.gyro_radps[k] / SkeletonDecoder::kGyroRadpsPerCount));
      counts[k + 3] = static_cast<std::int16_t>(std::lround(s.accel_mps2[k] / SkeletonDecoder::kAccelMps2PerCount));
    }
    const Bytes f = skeleton_frame(counts);
    e.bytes.insert(e.bytes.end(), f.begin(), f.end());
    e.expected.push_back(with_sensors(s, ImuSample::kGyro | ImuSample::kAccel));
  }
  e.tolerance.gyro_radps = 0.5 * SkeletonDecoder::kGyroRadpsPerCount + 1e-12;
  e.tolerance.accel_mps2 = 0.5 * SkeletonDecoder::kAccelMps2PerCount + 1e-12;
  return {e};
}

const ExampleRegistration kSkeletonExample("skeleton", skeleton_examples);

}  // namespace

}  // namespace imucal::examples
