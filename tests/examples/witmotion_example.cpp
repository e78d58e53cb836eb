// WitMotion normal protocol: our encoder's 0x51 (accel), 0x52 (gyro) and 0x54 (mag) frames,
// one sample each.
#include "example_stream.hpp"

#include "core/units.hpp"
#include "protocol/witmotion_encoder.hpp"

namespace imucal::examples {

namespace {

std::vector<ExampleStream> witmotion_examples(int samples) {
  const protocol::WitmotionOptions options;
  const protocol::WitmotionEncoder encoder(options);
  ExampleStream e;
  e.label = "Witmotion";
  e.serial_reads = true;
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = example_sample(i);
    encoder.encode(s, e.bytes);
    for (const std::uint8_t sensor : {ImuSample::kAccel, ImuSample::kGyro, ImuSample::kMag}) {
      e.expected.push_back(with_sensors(s, sensor));
    }
  }
  e.tolerance.accel_mps2 = 0.5 * options.accel_range_g * units::kStandardGravity_mps2 / 32768 + 1e-12;
  e.tolerance.gyro_radps = 0.5 * options.gyro_range_dps * units::kRadPerDeg / 32768 + 1e-12;
  e.tolerance.mag_uT = 0.5 * options.mag_uT_per_count + 1e-12;
  return {e};
}

const ExampleRegistration kWitmotionExample("witmotion", witmotion_examples);

}  // namespace

}  // namespace imucal::examples
